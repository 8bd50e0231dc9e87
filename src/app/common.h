// SPDX-License-Identifier: MIT
// What the subcommands share: option parsing helpers, configuration and source set-up.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cuboid/config.h"
#include "cuboid/detector.h"
#include "cuboid/status.h"
#include "drivers/frame_source.h"

namespace cuboid::app {

/// The bundled sample recording (fixtures/sample), found next to the executable's install
/// location or in the source tree it was built from; "" if neither exists.
std::string bundledSampleDir();

/// The configuration: the built-in default, or the file at `path` (errors name the file,
/// line and key).
Result<Config> loadConfig(const char* path);

/// A frame range "A:B" (inclusive; either side may be empty): frames A..B.
struct FrameRange {
  std::uint32_t first = 0;
  std::uint32_t last = UINT32_MAX;
};
Result<FrameRange> parseFrameRange(const char* text);

/// Parses a positive integer option value; errors name the option.
Result<long> parsePositive(const char* option, const char* text, long max);

/// True when `path` is an existing directory.
bool isDirectory(const std::string& path);

/// Creates `path` (and parents) if missing.
Status makeDirectories(const std::string& path);

/// Peak resident set size of this process, bytes (getrusage).
std::size_t peakRssBytes();

}  // namespace cuboid::app
