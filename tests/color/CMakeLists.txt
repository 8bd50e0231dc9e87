# SPDX-License-Identifier: MIT
# Tests of the color module: HSV, labelling, components, contours, voting, the whole stage.
cuboid_add_test(NAME color_tests
  SRCS hsv_test.cpp class_table_test.cpp components_test.cpp color_stage_test.cpp realdata_test.cpp
  LIBS cuboid_core cuboid_io)
