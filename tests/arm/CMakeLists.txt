# SPDX-License-Identifier: MIT
# fp_probe: deterministic floating-point workload compared host vs ARM by scripts/test-arm.sh
# and counted by scripts/count-insns.sh. A plain executable, not a gtest suite; the ctest
# below only checks that it runs (under the emulator when cross compiling).
add_executable(fp_probe fp_probe.cpp)
target_link_libraries(fp_probe PRIVATE cuboid_core)
cuboid_set_options(fp_probe)
add_test(NAME arm.fp_probe_runs COMMAND fp_probe 1)
set_tests_properties(arm.fp_probe_runs PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "convert +[0-9a-f]+ valid [1-9]")
