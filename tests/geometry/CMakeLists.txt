# SPDX-License-Identifier: MIT
# Tests of the geometry module.
cuboid_add_test(NAME geometry_tests
  SRCS geometry_stage_test.cpp
  LIBS cuboid_core)
