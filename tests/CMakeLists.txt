# SPDX-License-Identifier: MIT
# Test suites: one GoogleTest binary per module (see cuboid_add_test in cmake/).

add_library(cuboid_test_support STATIC support/alloc_guard.cpp support/test_paths.cpp support/run_command.cpp)
target_include_directories(cuboid_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cuboid_test_support PUBLIC cuboid_core)
if(CMAKE_CROSSCOMPILING_EMULATOR)
  string(REPLACE ";" " " _emu "${CMAKE_CROSSCOMPILING_EMULATOR}")
  set(_emu "${_emu} ")
else()
  set(_emu "")
endif()
target_compile_definitions(cuboid_test_support PRIVATE
  CUBOID_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CUBOID_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}"
  CUBOID_TEST_BINARY="$<TARGET_FILE:cuboid>"
  CUBOID_TEST_EMULATOR="${_emu}")
cuboid_set_options(cuboid_test_support)
add_dependencies(cuboid_test_support cuboid)

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(color)
add_subdirectory(geometry)
add_subdirectory(synth)
add_subdirectory(detector)
add_subdirectory(eval)
add_subdirectory(overlay)
add_subdirectory(drivers)
add_subdirectory(e2e)
add_subdirectory(peers)
add_subdirectory(arm)  # fp_probe (scripts/test-arm.sh, scripts/count-insns.sh)
add_subdirectory(hw)
