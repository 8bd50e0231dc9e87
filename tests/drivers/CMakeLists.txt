# SPDX-License-Identifier: MIT
# Tests of the drivers module (none yet).
