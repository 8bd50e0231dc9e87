# SPDX-License-Identifier: MIT
# Tests of the detector module (none yet).
