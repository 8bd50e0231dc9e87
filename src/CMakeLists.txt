# SPDX-License-Identifier: MIT
# cuboid_core: the algorithms (core, colour, geometry, detector). Links only Eigen.
add_library(cuboid_core STATIC)
add_library(cuboid::core ALIAS cuboid_core)
target_include_directories(cuboid_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(cuboid_core PUBLIC Eigen3::Eigen)
# Lets the allocation guard switch Eigen's heap off at run time (Eigen/src/Core/util/Memory.h).
target_compile_definitions(cuboid_core PUBLIC EIGEN_RUNTIME_NO_MALLOC EIGEN_MPL2_ONLY)
# Bit-identical results on x86-64, aarch64 and armhf (docs/ARM.md): Eigen's NEON pmadd is an
# explicit fused multiply-add (vfmaq_f32) that -ffp-contract=off cannot reach, and SSE vs
# scalar (armhf) code sums in different orders. Scalar Eigen is the same code everywhere.
# EIGEN_DONT_VECTORIZE alone would also drop fixed-size alignment to 0 (an ABI change vs
# code built with default Eigen, e.g. PCL); the two ALIGN_BYTES keep it at the SSE/NEON 16.
# PUBLIC so every translation unit that sees Eigen types agrees (ODR).
target_compile_definitions(cuboid_core PUBLIC EIGEN_DONT_VECTORIZE EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MAX_STATIC_ALIGN_BYTES=16)
cuboid_set_options(cuboid_core)

add_subdirectory(core)
add_subdirectory(color)
add_subdirectory(geometry)
add_subdirectory(detector)

# cuboid_io: recording and detection formats, as pure byte-span parsers and writers.
add_library(cuboid_io STATIC)
add_library(cuboid::io ALIAS cuboid_io)
target_link_libraries(cuboid_io PUBLIC cuboid_core)
cuboid_set_options(cuboid_io)
add_subdirectory(io)

# cuboid_synth: the synthetic scene generator (images + truth in memory).
add_library(cuboid_synth STATIC)
add_library(cuboid::synth ALIAS cuboid_synth)
target_link_libraries(cuboid_synth PUBLIC cuboid_core cuboid_io)
cuboid_set_options(cuboid_synth)
add_subdirectory(synth)

# cuboid_eval: scoring detections against truth (RECORDING.md "Scoring").
add_library(cuboid_eval STATIC eval/scoring.cpp)
add_library(cuboid::eval ALIAS cuboid_eval)
target_link_libraries(cuboid_eval PUBLIC cuboid_io)
cuboid_set_options(cuboid_eval)

# cuboid_overlay: annotated PNG overlays of detections (for people, not for the loop).
add_library(cuboid_overlay STATIC overlay/draw.cpp overlay/overlay.cpp overlay/png.cpp)
add_library(cuboid::overlay ALIAS cuboid_overlay)
target_link_libraries(cuboid_overlay PUBLIC cuboid_core)
cuboid_set_options(cuboid_overlay)
