# SPDX-License-Identifier: MIT
# Sources of the detector module, added to cuboid_core.
target_sources(cuboid_core PRIVATE placeholder.cpp)
