# SPDX-License-Identifier: MIT
cuboid_add_test(NAME eval_tests SRCS scoring_test.cpp LIBS cuboid_eval)
