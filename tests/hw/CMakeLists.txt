# SPDX-License-Identifier: MIT
# Hardware tests: need a real D435. Built only on request (`--target cuboid_hw_tests`) and
# never registered with ctest, so the default suite neither runs nor counts them.
add_executable(cuboid_hw_tests EXCLUDE_FROM_ALL d435_live_test.cpp)
target_link_libraries(cuboid_hw_tests PRIVATE cuboid_drivers GTest::gtest GTest::gtest_main)
cuboid_set_options(cuboid_hw_tests)
