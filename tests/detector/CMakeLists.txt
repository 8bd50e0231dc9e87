# SPDX-License-Identifier: MIT
cuboid_add_test(NAME detector_tests SRCS config_json_test.cpp detector_test.cpp
  LIBS cuboid_io cuboid_eval cuboid_synth cuboid_drivers cuboid_platform)
