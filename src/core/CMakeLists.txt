# SPDX-License-Identifier: MIT
target_sources(cuboid_core PRIVATE arena.cpp camera.cpp config.cpp detection_names.cpp status.cpp)
