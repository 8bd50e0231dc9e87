# SPDX-License-Identifier: MIT
# End-to-end: the cuboid executable on recordings (under qemu in the cross build).
cuboid_add_test(NAME e2e_tests SRCS cli_test.cpp golden_test.cpp LIBS cuboid_io LABELS e2e)
