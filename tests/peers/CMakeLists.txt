# SPDX-License-Identifier: MIT
# Tests of the comparison work (issue 8): ablations and `cuboid compare`. The test of the
# OpenCV/PCL reference itself (label peers) is added in bench/peers when it is built.
cuboid_add_test(NAME ablation_tests SRCS ablations_test.cpp LIBS cuboid_core cuboid_drivers cuboid_io)
# `cuboid compare` is a host-side benchmarking tool (its reference is the host's OpenCV/PCL
# build) and runs each approach in a fork(); forked children of a qemu-user process spin
# forever (seen with Debian's qemu 7.2), so its tests run on the host build only.
if(NOT CMAKE_CROSSCOMPILING)
  cuboid_add_test(NAME compare_tests SRCS compare_test.cpp LIBS cuboid_core cuboid_drivers cuboid_io)
endif()
