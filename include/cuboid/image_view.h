// SPDX-License-Identifier: MIT
// ImageView<T> (non-owning, strided) and Image<T> (owning, sized once) for 2-D pixel data.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>

namespace cuboid {

/// One RGB pixel, 8 bits a channel, in memory order R, G, B (as in a P6 file).
struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
};
static_assert(sizeof(Rgb8) == 3, "Rgb8 must be packed");

/// A width x height grid of T whose rows start strideBytes apart. Does not own `data`.
/// (x, y) = (column, row), (0, 0) is the top-left pixel. An empty view has data == nullptr.
template <typename T>
struct ImageView {
  int width = 0;
  int height = 0;
  std::size_t strideBytes = 0;
  T* data = nullptr;

  bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
  /// Rows are T-aligned when data is and strideBytes is a multiple of alignof(T) (Image
  /// guarantees both). The cast goes through void* because a direct byte-to-T cast trips
  /// -Wcast-align on strict-alignment targets (armhf) although it is correct here.
  T* row(int y) const {
    using Byte = std::conditional_t<std::is_const_v<T>, const unsigned char, unsigned char>;
    using Void = std::conditional_t<std::is_const_v<T>, const void, void>;
    Byte* bytes = reinterpret_cast<Byte*>(data) + static_cast<std::size_t>(y) * strideBytes;
    return static_cast<T*>(static_cast<Void*>(bytes));
  }
  T& at(int x, int y) const { return row(y)[x]; }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  /// The same pixels, read-only.
  ImageView<const T> asConst() const { return ImageView<const T>{width, height, strideBytes, data}; }
};

/// An image that owns its pixels. allocate() is the only call that touches the heap; rows
/// are padded to 64-byte multiples so each starts on a cache line.
template <typename T>
class Image {
public:
  static constexpr std::size_t kRowAlignment = 64;

  Image() = default;
  Image(int width, int height) { allocate(width, height); }

  /// (Re)allocates a zero-filled width x height image. Set-up only. Negative sizes give empty.
  void allocate(int width, int height) {
    if (width <= 0 || height <= 0) {
      storage_.reset();
      view_ = ImageView<T>{};
      return;
    }
    const std::size_t rowBytes = static_cast<std::size_t>(width) * sizeof(T);
    const std::size_t stride = (rowBytes + kRowAlignment - 1) / kRowAlignment * kRowAlignment;
    const std::size_t bytes = stride * static_cast<std::size_t>(height) + kRowAlignment;
    storage_.reset(new unsigned char[bytes]());
    const auto addr = reinterpret_cast<std::uintptr_t>(storage_.get());
    unsigned char* base = storage_.get() + ((kRowAlignment - addr % kRowAlignment) % kRowAlignment);
    view_ = ImageView<T>{width, height, stride, static_cast<T*>(static_cast<void*>(base))};  // 64-aligned
  }

  int width() const { return view_.width; }
  int height() const { return view_.height; }
  std::size_t strideBytes() const { return view_.strideBytes; }
  bool empty() const { return view_.empty(); }
  const ImageView<T>& view() { return view_; }
  ImageView<const T> view() const { return view_.asConst(); }
  T& at(int x, int y) { return view_.at(x, y); }
  const T& at(int x, int y) const { return view_.at(x, y); }
  T* row(int y) { return view_.row(y); }
  const T* row(int y) const { return view_.row(y); }

private:
  std::unique_ptr<unsigned char[]> storage_;
  ImageView<T> view_;
};

}  // namespace cuboid
