# SPDX-License-Identifier: MIT
# cuboid_platform: the OS seam (Sys) and its POSIX implementation.
add_library(cuboid_platform STATIC posix_sys.cpp)
add_library(cuboid::platform ALIAS cuboid_platform)
target_include_directories(cuboid_platform PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
cuboid_set_options(cuboid_platform)
