# SPDX-License-Identifier: MIT
# The `cuboid` executable.
add_executable(cuboid
  main.cpp
  cmd_detect.cpp
  cmd_eval.cpp
  cmd_bench.cpp
  cmd_synth.cpp
  cmd_info.cpp
  cmd_record.cpp
  cmd_compare.cpp
  cmd_config.cpp
  common.cpp
  live_device.cpp)
target_include_directories(cuboid PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(cuboid PRIVATE CUBOID_VERSION="${PROJECT_VERSION}" CUBOID_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(cuboid PRIVATE cuboid_core cuboid_io cuboid_synth cuboid_drivers cuboid_fake_device cuboid_platform cuboid_eval cuboid_overlay)
cuboid_set_options(cuboid)
if(CUBOID_STATIC)
  target_link_options(cuboid PRIVATE -static)
endif()
install(TARGETS cuboid RUNTIME DESTINATION bin)
