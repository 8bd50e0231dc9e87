// SPDX-License-Identifier: MIT
// The configuration file (JSON, documented in docs/CONFIG.md) <-> cuboid::Config.
#pragma once

#include <string>

#include "cuboid/config.h"
#include "cuboid/span.h"
#include "cuboid/status.h"

namespace cuboid::io {

/// Parses a configuration file. Every key is optional and defaults to Config::defaults()
/// (but "classes", when present, replaces the whole class list). Unknown keys, wrong types
/// and out-of-range values are errors naming the key, e.g.
/// `line 4, column 5: unknown key "color.minArea"` or `color.voteMaxOverlap = 1.5 is outside [0, 1]`.
Result<Config> parseConfigJson(ByteSpan text);

/// Writes `config` as a complete configuration file (every key). parseConfigJson() of the
/// result equals `config`; docs/default-config.json is writeConfigJson(Config::defaults()).
std::string writeConfigJson(const Config& config);

}  // namespace cuboid::io
