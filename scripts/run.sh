#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The main job, from a fresh clone: installs what is missing, builds cuboid (Release) and
# runs the detector - on a D435 when one is attached, else on the bundled sample
# recording (fixtures/sample). Extra arguments go to `cuboid detect`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-deps.sh host
mkdir -p build
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release >build/release.configure.log 2>&1 ||
  { cat build/release.configure.log; exit 1; }
cmake --build build/release -j"$(nproc 2>/dev/null || echo 2)" >&2
exec build/release/src/app/cuboid detect "$@"
