# SPDX-License-Identifier: MIT
# Tests of the synth module (none yet).
