# SPDX-License-Identifier: MIT
# Sources of the color module, added to cuboid_core.
set(_color_sources hsv.cpp class_table.cpp components.cpp contour.cpp color_stage.cpp)
list(TRANSFORM _color_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
target_sources(cuboid_core PRIVATE ${_color_sources})
# No fused multiply-add contraction: GCC contracts by default outside ISO C, and aarch64 has
# FMA, which would make the rectangle and moment floats differ from x86-64 in the last bit.
set_source_files_properties(${_color_sources} PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
