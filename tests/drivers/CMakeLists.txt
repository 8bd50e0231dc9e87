# SPDX-License-Identifier: MIT
# Tests of the drivers module: V4L2, discovery, HWM, calibration and D435Source against FakeSys.
add_executable(make_device_fixture make_device_fixture.cpp)
target_link_libraries(make_device_fixture PRIVATE cuboid_fake_device)
cuboid_set_options(make_device_fixture)

cuboid_add_test(NAME drivers_tests
  SRCS calibration_test.cpp hwm_test.cpp v4l2_device_test.cpp discovery_test.cpp d435_source_test.cpp
       fake_device_test.cpp app_test.cpp
  LIBS cuboid_drivers cuboid_fake_device cuboid_core)
