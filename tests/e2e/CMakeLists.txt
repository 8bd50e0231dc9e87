# SPDX-License-Identifier: MIT
# Tests of the e2e module (none yet).
