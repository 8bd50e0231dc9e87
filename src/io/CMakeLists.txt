# SPDX-License-Identifier: MIT
# Sources of the io module, added to cuboid_io.
target_sources(cuboid_io PRIVATE
  json.cpp
  netpbm.cpp
  camera_json.cpp
  truth_jsonl.cpp
  detection_jsonl.cpp
  config_json.cpp
)
