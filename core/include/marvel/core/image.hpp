// Image views over caller-owned pixel buffers (8-bit, 16-bit signed, float) and fixed image
// storage.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include "marvel/core/error.hpp"

namespace marvel::core {

/// Size of an image in pixels.
struct ImageSize {
  int width = 0;
  int height = 0;
  friend constexpr bool operator==(ImageSize, ImageSize) = default;
  [[nodiscard]] constexpr std::size_t pixels() const noexcept {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
};

/// A non-owning view of a 2-D image: `height` rows of `width` pixels, rows `stride` elements
/// apart (stride >= width). Pixel (x, y) has column x in [0, width), row y in [0, height),
/// row 0 at the top. The view never owns or frees its pixels; the caller keeps them alive.
/// `T` may be const-qualified for read-only views.
template <class T>
class ImageView {
 public:
  using value_type = std::remove_const_t<T>;

  constexpr ImageView() noexcept = default;
  /// Precondition (checked by make_view): data covers height*stride elements, 0 <= width <= stride.
  constexpr ImageView(T* data, int width, int height, std::ptrdiff_t stride) noexcept
      : data_(data), width_(width), height_(height), stride_(stride) {}

  /// Read-only view of a writable one.
  constexpr operator ImageView<const value_type>()
      const noexcept  // NOLINT(google-explicit-constructor)
      requires(!std::is_const_v<T>) {
    return {data_, width_, height_, stride_};
  }

  [[nodiscard]] constexpr int width() const noexcept { return width_; }
  [[nodiscard]] constexpr int height() const noexcept { return height_; }
  [[nodiscard]] constexpr ImageSize size() const noexcept { return {width_, height_}; }
  /// Distance between the starts of consecutive rows, in elements.
  [[nodiscard]] constexpr std::ptrdiff_t stride() const noexcept { return stride_; }
  [[nodiscard]] constexpr T* data() const noexcept { return data_; }
  [[nodiscard]] constexpr bool empty() const noexcept { return width_ <= 0 || height_ <= 0; }
  [[nodiscard]] constexpr bool contains(int x, int y) const noexcept {
    return x >= 0 && y >= 0 && x < width_ && y < height_;
  }

  /// Row y as a span of `width` pixels. Precondition: 0 <= y < height.
  [[nodiscard]] constexpr std::span<T> row(int y) const noexcept {
    return {data_ + static_cast<std::ptrdiff_t>(y) * stride_, static_cast<std::size_t>(width_)};
  }
  /// Pixel (x, y). Precondition: contains(x, y).
  [[nodiscard]] constexpr T& operator()(int x, int y) const noexcept {
    return data_[static_cast<std::ptrdiff_t>(y) * stride_ + x];
  }

  /// The sub-image with top-left (x, y) and size w x h, clipped to this image.
  [[nodiscard]] constexpr ImageView sub(int x, int y, int w, int h) const noexcept {
    const int x0 = x < 0 ? 0 : (x > width_ ? width_ : x);
    const int y0 = y < 0 ? 0 : (y > height_ ? height_ : y);
    const int x1 = x + w > width_ ? width_ : (x + w < x0 ? x0 : x + w);
    const int y1 = y + h > height_ ? height_ : (y + h < y0 ? y0 : y + h);
    return {data_ + static_cast<std::ptrdiff_t>(y0) * stride_ + x0, x1 - x0, y1 - y0, stride_};
  }

 private:
  T* data_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  std::ptrdiff_t stride_ = 0;
};

using ImageU8 = ImageView<std::uint8_t>;
using ImageS16 = ImageView<std::int16_t>;
using ImageF32 = ImageView<float>;
using ConstImageU8 = ImageView<const std::uint8_t>;
using ConstImageS16 = ImageView<const std::int16_t>;
using ConstImageF32 = ImageView<const float>;

/// Makes a checked view of `width` x `height` pixels over `pixels`, rows `stride` elements apart
/// (stride 0 means tightly packed). Errors: invalid_argument for negative sizes or stride < width,
/// capacity_exceeded when the buffer is too small for the image.
template <class T, std::size_t Extent>
[[nodiscard]] constexpr Result<ImageView<T>> make_view(std::span<T, Extent> pixels, int width,
                                                       int height,
                                                       std::ptrdiff_t stride = 0) noexcept {
  if (width < 0 || height < 0) return std::unexpected(Error::invalid_argument);
  if (stride == 0) stride = width;
  if (stride < width) return std::unexpected(Error::invalid_argument);
  if (height == 0 || width == 0) return ImageView<T>(pixels.data(), width, height, stride);
  const auto needed = static_cast<std::size_t>(height - 1) * static_cast<std::size_t>(stride) +
                      static_cast<std::size_t>(width);
  if (needed > pixels.size()) return std::unexpected(Error::capacity_exceeded);
  return ImageView<T>(pixels.data(), width, height, stride);
}

/// Fixed storage for one image of at most MaxWidth x MaxHeight pixels, packed rows. Lives in a
/// board's static arena; views of any size up to the capacity are handed out by view().
template <class T, int MaxWidth, int MaxHeight>
class ImageBuffer {
  static_assert(MaxWidth > 0 && MaxHeight > 0, "image capacity must be positive");

 public:
  static constexpr int kMaxWidth = MaxWidth;
  static constexpr int kMaxHeight = MaxHeight;

  /// A packed view of width x height pixels. Error: capacity_exceeded if larger than the buffer
  /// in either dimension, invalid_argument for negative sizes.
  [[nodiscard]] constexpr Result<ImageView<T>> view(int width, int height) noexcept {
    if (width > MaxWidth || height > MaxHeight) return std::unexpected(Error::capacity_exceeded);
    return make_view(std::span<T>(pixels_), width, height);
  }
  [[nodiscard]] constexpr Result<ImageView<T>> view(ImageSize size) noexcept {
    return view(size.width, size.height);
  }
  [[nodiscard]] constexpr std::span<T> pixels() noexcept { return pixels_; }

 private:
  /// Page-aligned: the filter planes' cache-line and page alignment (and with it the edge
  /// stage's speed, 0.3-0.4 ms per 8-view data set) does not depend on where the arena lies.
  alignas(4096) std::array<T, static_cast<std::size_t>(MaxWidth) *
                                  static_cast<std::size_t>(MaxHeight)> pixels_{};
};

}  // namespace marvel::core
