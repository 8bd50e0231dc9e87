# SPDX-License-Identifier: MIT
# cuboid_drivers: frame sources (recording replay, V4L2 capture, D435 device commands).
add_library(cuboid_drivers STATIC
  replay_source.cpp recording_writer.cpp
)
add_library(cuboid::drivers ALIAS cuboid_drivers)
target_include_directories(cuboid_drivers PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(cuboid_drivers PUBLIC cuboid_core cuboid_io cuboid_platform)
cuboid_set_options(cuboid_drivers)
