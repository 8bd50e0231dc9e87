# SPDX-License-Identifier: MIT
cuboid_add_test(NAME overlay_tests SRCS png_test.cpp overlay_test.cpp LIBS cuboid_overlay)
