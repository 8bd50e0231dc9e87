#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The whole test suite, from a fresh clone: installs what is missing, then builds and runs
# every suite twice (Release with warnings as errors; AddressSanitizer + UBSan), the
# OpenCV/PCL peer comparison, and the aarch64 build under qemu-user.
# Usage: scripts/test.sh   (CUBOID_TEST_QUICK=1 skips the sanitizer pass, CUBOID_TEST_ARM=0
#                           the ARM pass, CUBOID_TEST_PEERS=0 the OpenCV/PCL peer)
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
# The peer comparison (bench/peers, issue 8) needs OpenCV and PCL; CUBOID_TEST_PEERS=0 skips it.
peers=()
if [ "${CUBOID_TEST_PEERS:-1}" = 1 ]; then
  bash scripts/setup-deps.sh peers
  peers=(-DCUBOID_BUILD_PEERS=ON)
fi
run_suite "release" build/release -DCMAKE_BUILD_TYPE=Release "${peers[@]}"
# The ARM binary under qemu-user: its whole suite, and host == ARM output (issue 7).
if [ "${CUBOID_TEST_ARM:-1}" = 1 ]; then
  echo "== aarch64: cross build, tests under qemu, host-vs-ARM comparison"
  bash scripts/test-arm.sh --host-build build/release
fi
if [ "${CUBOID_TEST_QUICK:-0}" != 1 ]; then
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  run_suite "asan+ubsan" build/asan -DCMAKE_BUILD_TYPE=Debug "-DCUBOID_SANITIZE=address;undefined"
fi
echo "== all suites passed"
