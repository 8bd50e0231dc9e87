# SPDX-License-Identifier: MIT
cuboid_add_test(NAME core_tests
  SRCS status_test.cpp fixed_vector_test.cpp arena_test.cpp image_view_test.cpp camera_test.cpp
       config_test.cpp alloc_guard_test.cpp
  LIBS cuboid_core)
