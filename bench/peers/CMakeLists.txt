# SPDX-License-Identifier: MIT
# cuboid_peers: the same fused method on OpenCV + PCL, the reference of issue 8 (optional).
find_package(OpenCV QUIET COMPONENTS core imgproc)
# PCL's surface module lists VTK as optional; ConvexHull needs only qhull, and Debian's
# VTK config fails without MPI's CMake targets, so VTK is kept out of this directory.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK TRUE)
find_package(PCL 1.10 QUIET COMPONENTS common search kdtree sample_consensus segmentation surface)
if(NOT OpenCV_FOUND OR NOT PCL_FOUND)
  set(_missing "")
  if(NOT OpenCV_FOUND)
    list(APPEND _missing "OpenCV (libopencv-dev)")
  endif()
  if(NOT PCL_FOUND)
    list(APPEND _missing "PCL (libpcl-dev)")
  endif()
  message(WARNING "CUBOID_BUILD_PEERS=ON but ${_missing} not found: cuboid_peers is NOT built "
                  "(scripts/setup-deps.sh peers installs them)")
  return()
endif()
message(STATUS "cuboid_peers: OpenCV ${OpenCV_VERSION}, PCL ${PCL_VERSION}")

# One translation unit: PCL's templates are heavy to compile (build with -j1 or -j2).
add_executable(cuboid_peers peers.cpp)
target_include_directories(cuboid_peers PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
# The libraries' headers are not held to our warning set.
target_include_directories(cuboid_peers SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})
target_compile_definitions(cuboid_peers PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(cuboid_peers PRIVATE cuboid_core cuboid_io cuboid_drivers cuboid_platform
                      ${OpenCV_LIBS} ${PCL_LIBRARIES})
cuboid_set_options(cuboid_peers)

# The end-to-end test of the reference (label peers): only where it is built.
if(CUBOID_BUILD_TESTS AND TARGET cuboid_test_support)
  cuboid_add_test(NAME peers_e2e_tests SRCS ${PROJECT_SOURCE_DIR}/tests/peers/peers_e2e_test.cpp
                  LIBS cuboid_core cuboid_drivers cuboid_io LABELS peers)
  target_compile_definitions(peers_e2e_tests PRIVATE CUBOID_PEERS_BINARY="$<TARGET_FILE:cuboid_peers>")
  add_dependencies(peers_e2e_tests cuboid_peers)
endif()
