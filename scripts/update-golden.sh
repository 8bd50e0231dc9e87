#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Regenerates fixtures/<scene>/expected.jsonl (the golden detector output the e2e tests
# compare against) with the Release build. Run it only when a change of output is intended,
# and say why in the commit.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${CUBOID_BIN:-build/release/src/app/cuboid}
[ -x "$bin" ] || { echo "update-golden: build first (scripts/run.sh or cmake --build build/release)" >&2; exit 1; }
for dir in fixtures/*/; do
  [ -f "$dir/camera.json" ] && [ -f "$dir/truth.jsonl" ] || continue
  "$bin" detect --no-progress "$dir" > "$dir/expected.jsonl"
  echo "update-golden: $dir/expected.jsonl ($(wc -l < "$dir/expected.jsonl") frames)"
done
