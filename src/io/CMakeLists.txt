# SPDX-License-Identifier: MIT
# Sources of the io module, added to cuboid_io.
target_sources(cuboid_io PRIVATE placeholder.cpp)
