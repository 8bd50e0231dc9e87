// SPDX-License-Identifier: MIT
// Placeholder so the synth module has a translation unit until its sources land.
namespace cuboid::detail {
int synthModulePlaceholder() { return 0; }
}  // namespace cuboid::detail
