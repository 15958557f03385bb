// SPDX-License-Identifier: Apache-2.0
// Frame views (non-owning, strided) and owning move-only frames: the pixel containers of irnuc.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace irnuc {

/// Pixel sample types irnuc reads and writes.
enum class PixelType : std::uint8_t { u8, u16, f32 };

/// Bytes per sample of `t` (1, 2 or 4).
constexpr std::size_t pixel_size(PixelType t) noexcept {
  return t == PixelType::u8 ? 1 : t == PixelType::u16 ? 2 : 4;
}
/// "u8", "u16" or "f32".
const char* pixel_type_name(PixelType t) noexcept;
/// Parses "u8"/"uint8", "u16"/"uint16", "f32"/"float32"; throws std::invalid_argument otherwise.
PixelType parse_pixel_type(const std::string& s);

template <class T>
constexpr PixelType pixel_type_of() noexcept {
  using U = std::remove_const_t<T>;
  static_assert(std::is_same_v<U, std::uint8_t> || std::is_same_v<U, std::uint16_t> ||
                    std::is_same_v<U, float>,
                "irnuc pixels are uint8_t, uint16_t or float");
  if constexpr (std::is_same_v<U, std::uint8_t>)
    return PixelType::u8;
  else if constexpr (std::is_same_v<U, std::uint16_t>)
    return PixelType::u16;
  else
    return PixelType::f32;
}

/// A non-owning view of width×height samples; `stride` is the distance between rows in
/// elements (≥ width). Copying a view is O(1) and never copies pixels.
template <class T>
struct FrameView {
  T* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;

  FrameView() = default;
  FrameView(T* d, int w, int h, std::ptrdiff_t s = 0) noexcept
      : data(d), width(w), height(h), stride(s ? s : w) {}
  /// Views of T convert to views of const T.
  template <class U, class = std::enable_if_t<std::is_same_v<const U, T> && !std::is_same_v<U, T>>>
  FrameView(const FrameView<U>& o) noexcept  // NOLINT(google-explicit-constructor)
      : data(o.data), width(o.width), height(o.height), stride(o.stride) {}

  T* row(int y) const noexcept { return data + static_cast<std::ptrdiff_t>(y) * stride; }
  T& operator()(int x, int y) const noexcept { return row(y)[x]; }
  std::size_t pixels() const noexcept { return static_cast<std::size_t>(width) * height; }
  bool empty() const noexcept { return data == nullptr || width <= 0 || height <= 0; }
  bool contiguous() const noexcept { return stride == width; }
};

template <class T>
using ConstView = FrameView<const T>;

/// A type-erased read-only view: what a corrector accepts as input (u8, u16 or f32 samples).
struct AnyConstView {
  PixelType type = PixelType::f32;
  const void* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;  ///< in elements of `type`

  AnyConstView() = default;
  /// A view of `width`×`height` samples of `type` at `data`, rows `stride` elements apart.
  AnyConstView(PixelType type_, const void* data_, int width_, int height_,
               std::ptrdiff_t stride_) noexcept
      : type(type_), data(data_), width(width_), height(height_), stride(stride_) {}
  template <class T>
  AnyConstView(FrameView<T> v) noexcept  // NOLINT(google-explicit-constructor)
      : type(pixel_type_of<T>()),
        data(v.data),
        width(v.width),
        height(v.height),
        stride(v.stride) {}
  template <class T>
  ConstView<T> as() const noexcept {
    return ConstView<T>(static_cast<const T*>(data), width, height, stride);
  }
};

/// Copies any view into a float view of the same shape (values converted exactly). O(pixels).
/// Throws std::invalid_argument when the shapes differ.
void to_float(AnyConstView src, FrameView<float> dst);

/// An owning, contiguous, 64-byte aligned frame. Move-only: copying pixels is always explicit
/// (`clone()`). Allocation is O(width·height); zero-initialised.
template <class T>
class Frame {
 public:
  Frame() = default;
  Frame(int width, int height) : width_(width), height_(height) {
    if (width < 0 || height < 0) throw std::invalid_argument("irnuc::Frame: negative size");
    const std::size_t n = static_cast<std::size_t>(width) * height;
    const std::size_t bytes = ((n * sizeof(T) + 63) / 64) * 64;
    if (bytes) {
      data_.reset(static_cast<T*>(::operator new (bytes, std::align_val_t{64})));
      for (std::size_t i = 0; i < n; ++i) data_[i] = T{};
    }
  }
  Frame(Frame&&) noexcept = default;
  Frame& operator=(Frame&&) noexcept = default;
  Frame(const Frame&) = delete;
  Frame& operator=(const Frame&) = delete;

  Frame clone() const {
    Frame f(width_, height_);
    for (std::size_t i = 0; i < pixels(); ++i) f.data_[i] = data_[i];
    return f;
  }
  FrameView<T> view() noexcept { return {data_.get(), width_, height_, width_}; }
  ConstView<T> view() const noexcept { return {data_.get(), width_, height_, width_}; }
  T* data() noexcept { return data_.get(); }
  const T* data() const noexcept { return data_.get(); }
  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  std::size_t pixels() const noexcept { return static_cast<std::size_t>(width_) * height_; }
  T& operator()(int x, int y) noexcept { return data_[static_cast<std::size_t>(y) * width_ + x]; }
  const T& operator()(int x, int y) const noexcept {
    return data_[static_cast<std::size_t>(y) * width_ + x];
  }

 private:
  struct Free {
    void operator()(T* p) const noexcept { ::operator delete (p, std::align_val_t{64}); }
  };
  std::unique_ptr<T[], Free> data_;
  int width_ = 0;
  int height_ = 0;
};

}  // namespace irnuc
