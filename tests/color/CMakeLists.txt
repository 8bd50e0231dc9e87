# SPDX-License-Identifier: MIT
# Tests of the color module (none yet).
