# SPDX-License-Identifier: MIT
# Tests of the io module (formats) and of the replay source / recording writer.
cuboid_add_test(NAME io_tests
  SRCS json_test.cpp netpbm_test.cpp camera_json_test.cpp truth_jsonl_test.cpp detection_jsonl_test.cpp fixtures_test.cpp
  LIBS cuboid_io)
cuboid_add_test(NAME replay_tests
  SRCS replay_source_test.cpp
  LIBS cuboid_drivers cuboid_io)
