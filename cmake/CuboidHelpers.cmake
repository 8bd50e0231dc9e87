# SPDX-License-Identifier: MIT
# Shared build settings: warnings, sanitizers, and the one test helper.

# cuboid_set_options(TARGET): warnings (errors when CUBOID_WERROR) and sanitizers.
function(cuboid_set_options target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wnull-dereference
    -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
  # Bit-identical results on x86-64 and ARM (docs/ARM.md): GCC's default for GNU C++ is
  # -ffp-contract=fast, which fuses a*b+c into one FMA instruction wherever the target has
  # one. aarch64 always has FMA (fmadd/fmla), so it rounds once where x86-64 (SSE2 baseline,
  # no FMA) rounds twice, and results differ in the last bits. "off" keeps every multiply
  # and add separately rounded as written, on every target. (Explicit intrinsics are not
  # covered: see docs/ARM.md on Eigen's NEON pmadd.)
  target_compile_options(${target} PRIVATE -ffp-contract=off)
  if(CUBOID_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  cuboid_set_sanitizers(${target})
endfunction()

function(cuboid_set_sanitizers target)
  if(CUBOID_SANITIZE)
    string(REPLACE ";" "," _san "${CUBOID_SANITIZE}")
    # -O1 keeps sanitized test runs quick; it comes after the build type's -O0.
    target_compile_options(${target} PRIVATE -fsanitize=${_san} -fno-omit-frame-pointer -fno-sanitize-recover=all -O1)
    target_link_options(${target} PRIVATE -fsanitize=${_san})
  endif()
endfunction()

# cuboid_add_test(NAME name SRCS a.cpp b.cpp LIBS lib... [LABELS l...])
# One GoogleTest binary; its cases are discovered at test time (works under an emulator).
function(cuboid_add_test)
  cmake_parse_arguments(T "" "NAME" "SRCS;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SRCS})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} cuboid_test_support GTest::gtest GTest::gtest_main)
  cuboid_set_options(${T_NAME})
  set(_labels ${T_LABELS})
  if(NOT _labels)
    set(_labels unit)
  endif()
  gtest_discover_tests(${T_NAME}
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 60
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    PROPERTIES LABELS "${_labels}")
endfunction()
