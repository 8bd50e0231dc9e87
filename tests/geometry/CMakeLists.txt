# SPDX-License-Identifier: MIT
# Tests of the geometry module.
cuboid_add_test(NAME geometry_tests
  SRCS realdata_test.cpp registration_test.cpp ransac_plane_test.cpp grid_cluster_test.cpp brick_fit_test.cpp silhouette_fit_test.cpp geometry_stage_test.cpp
  LIBS cuboid_core)
