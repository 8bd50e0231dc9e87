# SPDX-License-Identifier: MIT
# Tests of the geometry module (none yet).
