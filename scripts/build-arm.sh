#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# One command for the board: cross-compiles a stripped `cuboid` and prints its size.
#
# Usage: scripts/build-arm.sh [aarch64|armhf] [--static]     (default: aarch64)
#   -> out/cuboid-aarch64            dynamic: needs the board's glibc >= 2.36 (Debian 12 /
#                                    Ubuntu 22.10+) and libusb-1.0 + libstdc++ installed
#   -> out/cuboid-aarch64-static     fully static: runs on any aarch64 Linux distribution
# Copy it to the board (scp out/cuboid-aarch64 board:) and run `./cuboid-aarch64 info`.
#
# --static builds without the libusb command channel (-DCUBOID_WITH_LIBUSB=OFF): Debian's
# libusb-1.0.a needs libudev, and Debian ships no static libudev. V4L2 streaming does not
# need libusb, so the static binary still captures; see docs/ARM.md.
# Builds only the `cuboid` target (no tests) in build/board-<arch>[-static]; the tests run
# through scripts/test-arm.sh.
set -euo pipefail
cd "$(dirname "$0")/.."

arch=aarch64
static=0
for a in "$@"; do
  case "$a" in
    aarch64|arm64) arch=aarch64 ;;
    armhf|arm) arch=armhf ;;
    --static) static=1 ;;
    -h|--help) sed -n '3,15p' "$0"; exit 0 ;;
    *) echo "build-arm: unknown argument '$a' (aarch64|armhf, --static)" >&2; exit 2 ;;
  esac
done
case "$arch" in
  aarch64) triple=aarch64-linux-gnu ;;
  armhf) triple=arm-linux-gnueabihf ;;
esac

bash scripts/setup-deps.sh host cross

name="cuboid-$arch"
extra=()
if [ "$static" = 1 ]; then
  name="$name-static"
  extra=(-DCUBOID_STATIC=ON -DCUBOID_WITH_LIBUSB=OFF)
fi
dir="build/board-${name#cuboid-}"
jobs=$(nproc 2>/dev/null || echo 2)

# 1. Configure: Release, warnings as errors, no tests (the board binary only).
cmake -S . -B "$dir" --toolchain "toolchains/$triple.cmake" -DCMAKE_BUILD_TYPE=Release \
  -DCUBOID_WERROR=ON -DCUBOID_BUILD_TESTS=OFF -DCUBOID_BUILD_BENCH=OFF "${extra[@]}" >"$dir.configure.log" 2>&1 \
  || { cat "$dir.configure.log" >&2; exit 1; }
# 2. Build only the executable.
cmake --build "$dir" -j"$jobs" --target cuboid
# 3. Strip a copy into out/ (the build tree keeps its symbols for debugging).
mkdir -p out
"$triple-strip" --strip-all -o "out/$name" "$dir/src/app/cuboid"
# 4. Check it starts (under qemu-user when available) and report.
qemu=$([ "$arch" = aarch64 ] && echo qemu-aarch64 || echo qemu-arm)
if command -v "$qemu" >/dev/null; then
  "$qemu" -L "/usr/$triple" "out/$name" --version >/dev/null || { echo "build-arm: out/$name does not run under $qemu" >&2; exit 1; }
fi
size=$(stat -c %s "out/$name")
kind=$([ "$static" = 1 ] && echo "static" || echo "dynamic")
echo "build-arm: out/$name ($arch, $kind, stripped): $size bytes ($(( (size + 1023) / 1024 )) KiB)"
