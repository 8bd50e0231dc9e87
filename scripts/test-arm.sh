#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The ARM test run: cross-builds cuboid and its whole test suite for aarch64 (warnings as
# errors), runs every ctest (unit + e2e) under qemu-user, then requires the host build and
# the ARM build to print byte-identical stdout for each command in scripts/arm-compare.txt.
#
# Usage: scripts/test-arm.sh [--arch aarch64|armhf] [--host-build DIR] [--compare-only]
#   --arch          target (default aarch64; armhf runs the same steps with qemu-arm)
#   --host-build    host build dir to compare against (default build/host-release; it is
#                   configured if needed and only `cuboid` and `fp_probe` are built; pass
#                   build/release to reuse scripts/test.sh's Release tree)
#   --compare-only  skip the cross ctest run (still builds what the comparison needs)
# Environment: CUBOID_ARM_JOBS (default nproc). Exit 0 only when the cross build is
# warning-free, every ctest passes and every comparison is identical.
#
# The comparison (step 4): each line of scripts/arm-compare.txt is a bash command using
# $CUBOID / $FP_PROBE (the programs, with the emulator prefix on ARM), $TMP and $SRC; see
# that file. Exit status and stdout must match after masking "ms" timings. On a mismatch
# the diff is printed and both outputs are kept in <cross build>/arm-compare/.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)

arch=aarch64
host_dir=build/host-release
run_ctest=1
while [ $# -gt 0 ]; do
  case "$1" in
    --arch) arch=${2:?--arch needs a value}; shift ;;
    --host-build) host_dir=${2:?--host-build needs a value}; shift ;;
    --compare-only) run_ctest=0 ;;
    -h|--help) sed -n '3,19p' "$0"; exit 0 ;;
    *) echo "test-arm: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done
case "$arch" in
  aarch64) triple=aarch64-linux-gnu; qemu="qemu-aarch64" ;;
  armhf) triple=arm-linux-gnueabihf; qemu="qemu-arm" ;;
  *) echo "test-arm: --arch must be aarch64 or armhf, not '$arch'" >&2; exit 2 ;;
esac
jobs=${CUBOID_ARM_JOBS:-$(nproc 2>/dev/null || echo 2)}
cross_dir=build/$arch-release
t0=$(date +%s)

# 1. Dependencies: host toolchain plus the cross set (compilers, qemu-user, multiarch libs).
bash scripts/setup-deps.sh host cross

# 2. Cross build, same settings as `cmake --preset $arch-release`.
echo "== test-arm: configure and build $arch ($cross_dir)"
mkdir -p build
cmake -S . -B "$cross_dir" --toolchain "toolchains/$triple.cmake" -DCMAKE_BUILD_TYPE=Release \
  -DCUBOID_WERROR=ON >"$cross_dir.configure.log" 2>&1 || { cat "$cross_dir.configure.log" >&2; exit 1; }
if [ "$run_ctest" = 1 ]; then
  cmake --build "$cross_dir" -j"$jobs"
else
  cmake --build "$cross_dir" -j"$jobs" --target cuboid fp_probe
fi
t1=$(date +%s)

# 3. Every test of the suite, each binary under qemu-user (CMAKE_CROSSCOMPILING_EMULATOR).
if [ "$run_ctest" = 1 ]; then
  echo "== test-arm: ctest under $qemu"
  (cd "$cross_dir" && ctest --output-on-failure -j"$jobs" --timeout 900)
fi
t2=$(date +%s)

# 4. Host reference build (only the programs the comparison runs).
echo "== test-arm: host build for comparison ($host_dir)"
if [ ! -f "$host_dir/CMakeCache.txt" ]; then
  cmake -S . -B "$host_dir" -DCMAKE_BUILD_TYPE=Release -DCUBOID_WERROR=ON >"$host_dir.configure.log" 2>&1 \
    || { cat "$host_dir.configure.log" >&2; exit 1; }
fi
cmake --build "$host_dir" -j"$jobs" --target cuboid fp_probe

# 5. Compare host and ARM stdout, command by command.
mask_timings() {  # "ms": 0.84 -> "ms": _   (also "stage_ms" etc.)
  sed -E 's/("([A-Za-z0-9_]*_)?ms" *: *)-?[0-9][0-9.eE+-]*/\1_/g'
}
run_line() {  # out_file, program prefix ("" or emulator), build dir, tmp dir, command line
  local out=$1 prefix=$2 dir=$3 tmp=$4 line=$5 rc=0
  CUBOID="$prefix$src/$dir/src/app/cuboid" FP_PROBE="$prefix$src/$dir/tests/arm/fp_probe" \
    TMP="$tmp" SRC="$src" bash -c "$line" >"$out.raw" 2>"$out.stderr" </dev/null || rc=$?
  { mask_timings <"$out.raw"; echo "[exit status $rc]"; } >"$out"
}

cmp_dir=$cross_dir/arm-compare
rm -rf "$cmp_dir"
mkdir -p "$cmp_dir"
emu="$qemu -L /usr/$triple "
n=0; same=0; differ=0
while IFS= read -r line || [ -n "$line" ]; do
  case "$line" in ''|'#'*) continue ;; esac
  n=$((n + 1))
  mkdir -p "$cmp_dir/$n/host-tmp" "$cmp_dir/$n/$arch-tmp"
  printf '%s\n' "$line" >"$cmp_dir/$n/command"
  run_line "$cmp_dir/$n/host.out" "" "$host_dir" "$src/$cmp_dir/$n/host-tmp" "$line"
  run_line "$cmp_dir/$n/$arch.out" "$emu" "$cross_dir" "$src/$cmp_dir/$n/$arch-tmp" "$line"
  # A program that did not run at all (126/127: not executable / not found) on both sides
  # would compare equal: count it as a failure, not as identical.
  if grep -qxE '\[exit status (126|127)\]' "$cmp_dir/$n/host.out" "$cmp_dir/$n/$arch.out"; then
    differ=$((differ + 1))
    echo "   NOT RUN    [$n] $line"
    cat "$cmp_dir/$n/host.out.stderr" "$cmp_dir/$n/$arch.out.stderr" | head -5 | sed 's/^/      /'
  elif cmp -s "$cmp_dir/$n/host.out" "$cmp_dir/$n/$arch.out"; then
    same=$((same + 1))
    echo "   identical  [$n] $line ($(wc -c <"$cmp_dir/$n/host.out.raw") bytes, $(tail -1 "$cmp_dir/$n/host.out" | tr -d '[]'))"
  else
    differ=$((differ + 1))
    echo "   DIFFERENT  [$n] $line"
    diff "$cmp_dir/$n/host.out" "$cmp_dir/$n/$arch.out" | head -20 | sed 's/^/      /'
  fi
done <scripts/arm-compare.txt
t3=$(date +%s)

echo "== test-arm: $arch build $((t1 - t0)) s, ctest $((t2 - t1)) s, compare $((t3 - t2)) s"
echo "== test-arm: host vs $arch: $same of $n commands identical, $differ different"
[ "$differ" -eq 0 ] && [ "$n" -gt 0 ]
