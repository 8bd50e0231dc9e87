#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The whole test suite, from a fresh clone: installs what is missing, then builds and runs
# every suite twice (Release with warnings as errors; AddressSanitizer + UBSan).
# Usage: scripts/test.sh            (set CUBOID_TEST_QUICK=1 to skip the sanitizer pass)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)

bash scripts/setup-deps.sh host

run_suite() {  # name, build dir, extra cmake args...
  local name=$1 dir=$2
  shift 2
  echo "== $name: configure and build ($dir)"
  cmake -S . -B "$dir" -DCUBOID_WERROR=ON "$@" >"$dir.configure.log" 2>&1 || { cat "$dir.configure.log"; return 1; }
  cmake --build "$dir" -j"$jobs"
  echo "== $name: tests"
  (cd "$dir" && ctest --output-on-failure -j"$jobs" --timeout 900)
}

mkdir -p build
run_suite "release" build/release -DCMAKE_BUILD_TYPE=Release
if [ "${CUBOID_TEST_QUICK:-0}" != 1 ]; then
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  run_suite "asan+ubsan" build/asan -DCMAKE_BUILD_TYPE=Debug "-DCUBOID_SANITIZE=address;undefined"
fi
echo "== all suites passed"
