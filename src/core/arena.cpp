// SPDX-License-Identifier: MIT
// Arena: bump allocation over one block reserved at start-up.
#include "core/arena.h"

namespace cuboid {

void Arena::reserve(std::size_t bytes) {
  // Over-allocate by one alignment unit so the usable base can be rounded up.
  block_.reset(new unsigned char[bytes + kAlignment]);
  const auto addr = reinterpret_cast<std::uintptr_t>(block_.get());
  base_ = block_.get() + ((kAlignment - addr % kAlignment) % kAlignment);
  capacity_ = bytes;
  used_ = 0;
  highWater_ = 0;
  failures_ = 0;
}

void* Arena::allocateBytes(std::size_t bytes) {
  const std::size_t rounded = (bytes + kAlignment - 1) / kAlignment * kAlignment;
  // Compare against what is left, not used_ + rounded, so huge requests cannot wrap.
  if (rounded < bytes || rounded > capacity_ - used_) {
    ++failures_;
    return nullptr;
  }
  void* p = base_ + used_;
  used_ += rounded;
  if (used_ > highWater_) highWater_ = used_;
  return p;
}

}  // namespace cuboid
