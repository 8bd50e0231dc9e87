# SPDX-License-Identifier: MIT
# cuboid_drivers: frame sources (recording replay, V4L2 capture, D435 device commands).
add_library(cuboid_drivers STATIC
  replay_source.cpp recording_writer.cpp
  v4l2_device.cpp
  d435_discovery.cpp
  d435_hwm.cpp
  d435_calibration.cpp
  d435_source.cpp
)
add_library(cuboid::drivers ALIAS cuboid_drivers)
target_include_directories(cuboid_drivers PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(cuboid_drivers PUBLIC cuboid_core cuboid_io cuboid_platform)
cuboid_set_options(cuboid_drivers)

# Optional libusb bulk HWM channel (D435.md 4.1 B); the XU channel needs no library.
set(_cuboid_libusb FALSE)
if(CUBOID_WITH_LIBUSB)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(LIBUSB QUIET IMPORTED_TARGET libusb-1.0)
  endif()
  if(LIBUSB_FOUND)
    set(_cuboid_libusb TRUE)
  else()
    message(STATUS "cuboid: libusb-1.0 not found; building without the USB bulk HWM channel")
  endif()
endif()
if(_cuboid_libusb)
  target_sources(cuboid_drivers PRIVATE d435_usb.cpp)
  target_link_libraries(cuboid_drivers PUBLIC PkgConfig::LIBUSB)
else()
  target_sources(cuboid_drivers PRIVATE d435_usb_none.cpp)
endif()

# Test hook: the fake D435 (tests/drivers/fake_sys.cpp). The driver tests use it, and so does
# the app's hidden `--fake-device DIR` option, so it is built with or without the tests.
add_library(cuboid_fake_device STATIC ${PROJECT_SOURCE_DIR}/tests/drivers/fake_sys.cpp)
target_include_directories(cuboid_fake_device PUBLIC ${PROJECT_SOURCE_DIR}/tests/drivers)
target_link_libraries(cuboid_fake_device PUBLIC cuboid_drivers)
cuboid_set_options(cuboid_fake_device)
