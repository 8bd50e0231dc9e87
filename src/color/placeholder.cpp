// SPDX-License-Identifier: MIT
// Placeholder so the color module has a translation unit until its sources land.
namespace cuboid::detail {
int colorModulePlaceholder() { return 0; }
}  // namespace cuboid::detail
