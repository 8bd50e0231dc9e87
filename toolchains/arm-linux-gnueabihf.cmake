# SPDX-License-Identifier: MIT
# Cross toolchain for 32-bit ARM boards (ARMv7-A hard-float, e.g. Raspberry Pi 2/3 on a
# 32-bit OS, BeagleBone) with Debian's g++-arm-linux-gnueabihf; ctest runs under qemu-arm.
#
#   cmake -S . -B build/armhf --toolchain toolchains/arm-linux-gnueabihf.cmake
#   (or: cmake --preset armhf-release)
#
# Debian's armhf baseline is ARMv7-A + VFPv3-D16, Thumb-2, no NEON by default; we keep that
# baseline so the binary runs on every armhf board. Library layout as in
# aarch64-linux-gnu.cmake, with arm-linux-gnueabihf in place of aarch64-linux-gnu.
set(CUBOID_CROSS_TRIPLE arm-linux-gnueabihf)
set(CUBOID_CROSS_QEMU qemu-arm)
set(CMAKE_SYSTEM_PROCESSOR armv7l)
include(${CMAKE_CURRENT_LIST_DIR}/cuboid-debian-cross.cmake)
