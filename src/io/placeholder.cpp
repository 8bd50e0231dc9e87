// SPDX-License-Identifier: MIT
// Placeholder so the io module has a translation unit until its sources land.
namespace cuboid::detail {
int ioModulePlaceholder() { return 0; }
}  // namespace cuboid::detail
