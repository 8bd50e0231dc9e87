# SPDX-License-Identifier: MIT
# Sources of the synth module, added to cuboid_synth.
target_sources(cuboid_synth PRIVATE raycast.cpp scenes.cpp scene_generator.cpp)
# Bit-identical output on x86-64 and aarch64: never fuse a*b+c into one FMA (GCC fuses on
# aarch64 unless told not to), so every operation rounds the same way on both.
target_compile_options(cuboid_synth PRIVATE -ffp-contract=off)
