# SPDX-License-Identifier: MIT
# cuboid: coloured-brick detection from RealSense D435 colour + depth.
cmake_minimum_required(VERSION 3.16)
project(cuboid VERSION 0.1.0 LANGUAGES CXX)

option(CUBOID_BUILD_TESTS "Build the GoogleTest suites" ON)
option(CUBOID_BUILD_BENCH "Build the Google Benchmark targets" OFF)
option(CUBOID_BUILD_PEERS "Build the OpenCV/PCL peer implementation under bench/ (needs both)" OFF)
option(CUBOID_WITH_LIBUSB "Build the libusb bulk command channel for the D435" ON)
option(CUBOID_WERROR "Treat compiler warnings as errors" OFF)
option(CUBOID_STATIC "Link the cuboid executable fully statically" OFF)
set(CUBOID_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. \"address;undefined\"")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(CuboidHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

if(CUBOID_BUILD_TESTS)
  enable_testing()
  if(CMAKE_CROSSCOMPILING)
    include(CuboidCrossGTest)  # target GoogleTest: multiarch package, else built from source
  else()
    find_package(GTest REQUIRED)
  endif()
  include(GoogleTest)
endif()

add_subdirectory(platform)
add_subdirectory(src)
add_subdirectory(drivers)
add_subdirectory(src/app)
if(CUBOID_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(CUBOID_BUILD_BENCH OR CUBOID_BUILD_PEERS)
  add_subdirectory(bench)
endif()
