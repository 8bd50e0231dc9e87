# SPDX-License-Identifier: MIT
# Tests of the io module (none yet).
