# SPDX-License-Identifier: MIT
# Sources of the geometry module, added to cuboid_core.
target_sources(cuboid_core PRIVATE depth_points.cpp ransac_plane.cpp grid_cluster.cpp brick_fit.cpp silhouette_fit.cpp geometry_stage.cpp)
