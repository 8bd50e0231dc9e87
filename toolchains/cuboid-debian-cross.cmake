# SPDX-License-Identifier: MIT
# Shared body of the Debian cross toolchain files: the including file sets
# CUBOID_CROSS_TRIPLE (GNU triple, also the Debian multiarch directory name),
# CUBOID_CROSS_QEMU (qemu-user binary) and CMAKE_SYSTEM_PROCESSOR.
#
# CMake reads a toolchain file several times (once per try_compile project), so everything
# here is idempotent and depends only on the variables above.
if(NOT CUBOID_CROSS_TRIPLE OR NOT CUBOID_CROSS_QEMU)
  message(FATAL_ERROR "cuboid-debian-cross.cmake: include it from toolchains/<triple>.cmake")
endif()

set(CMAKE_SYSTEM_NAME Linux)

# 1. Compilers. Debian installs them as /usr/bin/<triple>-g++ (packages g++-<triple>).
#    Searching by name lets a non-default prefix work via PATH.
find_program(CUBOID_CROSS_CXX NAMES ${CUBOID_CROSS_TRIPLE}-g++ ${CUBOID_CROSS_TRIPLE}-g++-12)
find_program(CUBOID_CROSS_CC NAMES ${CUBOID_CROSS_TRIPLE}-gcc ${CUBOID_CROSS_TRIPLE}-gcc-12)
if(NOT CUBOID_CROSS_CXX)
  message(FATAL_ERROR "${CUBOID_CROSS_TRIPLE}-g++ not found: run `scripts/setup-deps.sh cross` "
                      "(installs g++-${CUBOID_CROSS_TRIPLE})")
endif()
set(CMAKE_CXX_COMPILER ${CUBOID_CROSS_CXX})
if(CUBOID_CROSS_CC)
  set(CMAKE_C_COMPILER ${CUBOID_CROSS_CC})  # only needed when a C dependency is built
endif()
# The multiarch directory; CMake would detect it from the compiler, set it so find_* and
# find_package look in lib/<triple> before anything else.
set(CMAKE_LIBRARY_ARCHITECTURE ${CUBOID_CROSS_TRIPLE})

# 2. Find-root modes. Programs (cmake helpers, pkg-config) are the host's; libraries,
#    headers and packages only under the roots. The roots are the cross sysroot and "/":
#    "/" is needed for the multiarch packages in /usr/lib/<triple> and for Eigen's
#    architecture-independent headers and config. Host libraries are not picked up because
#    CMake searches lib/<triple> (CMAKE_LIBRARY_ARCHITECTURE) and Debian keeps no host
#    libraries in plain /usr/lib; a wrong-arch library would fail at link time anyway.
set(CMAKE_FIND_ROOT_PATH /usr/${CUBOID_CROSS_TRIPLE} /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# 3. pkg-config (libusb-1.0 is found with it): only the target's .pc files, never the
#    host's /usr/lib/x86_64-linux-gnu/pkgconfig. PKG_CONFIG_LIBDIR replaces the default path.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${CUBOID_CROSS_TRIPLE}/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "")

# 4. Emulator: ctest, gtest_discover_tests and add_custom_command(... $<TARGET_FILE:x>)
#    prefix target executables with it. -L makes qemu's ELF loader and the guest's
#    ld.so find the cross libc in /usr/<triple>/lib; multiarch libraries (libusb) are found
#    in /usr/lib/<triple> because qemu falls back to the host path when a file is absent
#    under the -L prefix.
find_program(CUBOID_CROSS_QEMU_BIN NAMES ${CUBOID_CROSS_QEMU})
if(CUBOID_CROSS_QEMU_BIN)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${CUBOID_CROSS_QEMU_BIN};-L;/usr/${CUBOID_CROSS_TRIPLE}")
else()
  message(WARNING "${CUBOID_CROSS_QEMU} not found (package qemu-user): the build works, "
                  "but ctest cannot run the ${CUBOID_CROSS_TRIPLE} tests")
endif()
