# SPDX-License-Identifier: MIT
# Cross toolchain for 64-bit ARM boards (aarch64, e.g. Jetson, Raspberry Pi 4/5, RK3588)
# with Debian's g++-aarch64-linux-gnu; ctest runs the target binaries under qemu-user.
#
#   cmake -S . -B build/aarch64 --toolchain toolchains/aarch64-linux-gnu.cmake
#   (or: cmake --preset aarch64-release)
#
# Target libraries come from two places, both searched for the target only:
#   /usr/aarch64-linux-gnu          the cross libc/libstdc++ (libc6-dev-arm64-cross)
#   /usr/lib/aarch64-linux-gnu      Debian multiarch packages (libusb-1.0-0-dev:arm64,
#                                   libgtest-dev:arm64), installed by scripts/setup-deps.sh cross
# Eigen is header-only and architecture-independent: the host's /usr/include/eigen3 is used
# as is (its CMake package lives in /usr/share/eigen3/cmake, found via the "/" root below).
set(CUBOID_CROSS_TRIPLE aarch64-linux-gnu)
set(CUBOID_CROSS_QEMU qemu-aarch64)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/cuboid-debian-cross.cmake)
