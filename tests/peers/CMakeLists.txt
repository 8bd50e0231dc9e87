# SPDX-License-Identifier: MIT
# Tests of the comparison work (issue 8): ablations and `cuboid compare`. The test of the
# OpenCV/PCL reference itself (label peers) is added in bench/peers when it is built.
cuboid_add_test(NAME ablation_tests SRCS ablations_test.cpp LIBS cuboid_core cuboid_drivers cuboid_io)
cuboid_add_test(NAME compare_tests SRCS compare_test.cpp LIBS cuboid_core cuboid_drivers cuboid_io)
