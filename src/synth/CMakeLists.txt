# SPDX-License-Identifier: MIT
# Sources of the synth module, added to cuboid_synth.
target_sources(cuboid_synth PRIVATE placeholder.cpp)
