// SPDX-License-Identifier: MIT
// Placeholder so the drivers library has a translation unit until its sources land.
namespace cuboid::detail {
int driversPlaceholder() { return 0; }
}  // namespace cuboid::detail
