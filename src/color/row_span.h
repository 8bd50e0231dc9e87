// SPDX-License-Identifier: MIT
// RowSpan: the columns of one class-map row outside which every label is 0.
#pragma once

#include <cstdint>

namespace cuboid {

/// Columns [x0, x1) of a class-map row; every label of the row outside them is 0. Empty when
/// x0 >= x1. ClassTable::labelImage() writes one a row (the chunks it looked up), and
/// ComponentLabeler::label() reads only those columns, so the ground between and beside the
/// labelled parts of a frame is not scanned a second time.
struct RowSpan {
  std::int32_t x0 = 0, x1 = 0;
};

}  // namespace cuboid
