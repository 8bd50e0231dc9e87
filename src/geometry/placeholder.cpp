// SPDX-License-Identifier: MIT
// Placeholder so the geometry module has a translation unit until its sources land.
namespace cuboid::detail {
int geometryModulePlaceholder() { return 0; }
}  // namespace cuboid::detail
