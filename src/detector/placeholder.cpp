// SPDX-License-Identifier: MIT
// Placeholder so the detector module has a translation unit until its sources land.
namespace cuboid::detail {
int detectorModulePlaceholder() { return 0; }
}  // namespace cuboid::detail
