# SPDX-License-Identifier: MIT
# Tests of the synth module: ray casting, the generator's truth against its own images, the CLI
# and the bundled fixture's regeneration.
cuboid_add_test(NAME synth_tests
  SRCS raycast_test.cpp scene_generator_test.cpp synth_cli_test.cpp
  LIBS cuboid_synth cuboid_io cuboid_platform)
