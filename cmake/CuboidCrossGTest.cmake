# SPDX-License-Identifier: MIT
# GoogleTest for a cross build (included from CMakeLists.txt only when CMAKE_CROSSCOMPILING).
#
# 1. Prefer the target's packaged GoogleTest: Debian ships libgtest-dev:arm64/:armhf as
#    multiarch packages (Multi-Arch: same, static libs + GTestConfig.cmake in
#    /usr/lib/<triple>/cmake/GTest), installed by `scripts/setup-deps.sh cross`.
# 2. Otherwise (or with -DCUBOID_GTEST_FROM_SOURCE=ON) build it from the sources that the
#    host's `googletest` package puts in /usr/src/googletest, with the cross compiler,
#    and provide the same GTest::gtest / GTest::gtest_main / GTest::gmock targets.
# The host build never comes here: it uses find_package(GTest) as before.
option(CUBOID_GTEST_FROM_SOURCE "Cross builds: build GoogleTest from source instead of the target package" OFF)
set(CUBOID_GTEST_SOURCE_DIR "/usr/src/googletest" CACHE PATH "GoogleTest sources for cross builds")

if(NOT CUBOID_GTEST_FROM_SOURCE)
  find_package(GTest CONFIG QUIET)
endif()

if(GTest_FOUND AND TARGET GTest::gtest AND TARGET GTest::gtest_main)
  message(STATUS "cuboid: target GoogleTest ${GTest_VERSION} from ${GTest_DIR}")
else()
  if(NOT EXISTS "${CUBOID_GTEST_SOURCE_DIR}/CMakeLists.txt")
    message(FATAL_ERROR "cuboid: no GoogleTest for ${CMAKE_SYSTEM_PROCESSOR}: install "
                        "libgtest-dev:<arch> or the `googletest` sources (scripts/setup-deps.sh cross), "
                        "or configure with -DCUBOID_BUILD_TESTS=OFF")
  endif()
  message(STATUS "cuboid: building GoogleTest from ${CUBOID_GTEST_SOURCE_DIR} for ${CMAKE_SYSTEM_PROCESSOR}")
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
  set(gtest_force_shared_crt OFF CACHE BOOL "" FORCE)
  # EXCLUDE_FROM_ALL: only what our tests link gets built.
  add_subdirectory(${CUBOID_GTEST_SOURCE_DIR} ${CMAKE_BINARY_DIR}/_deps/googletest EXCLUDE_FROM_ALL)
  foreach(_lib gtest gtest_main gmock gmock_main)
    if(TARGET ${_lib} AND NOT TARGET GTest::${_lib})
      add_library(GTest::${_lib} ALIAS ${_lib})
    endif()
  endforeach()
  set(GTest_FOUND TRUE)
endif()
