// Owning images for non-core code (sim, tools, tests): packed pixels in a vector, core views.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "marvel/core/image.hpp"

namespace marvel::imageio {

/// One 8-bit colour pixel in file order (red, green, blue); exactly three bytes, no padding, so
/// a row of Rgb8 has the byte layout of a PNG RGB scanline.
struct Rgb8 {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  friend constexpr bool operator==(Rgb8, Rgb8) = default;
};
static_assert(sizeof(Rgb8) == 3, "Rgb8 must be three packed bytes");

/// An image that owns its pixels: `height` rows of `width` pixels, packed (stride == width),
/// row 0 at the top, in one std::vector. Views handed out by view() stay valid until the image
/// is destroyed, moved from or assigned to.
template <class T>
class Image {
 public:
  using value_type = T;

  Image() = default;
  /// width x height pixels, all equal to `fill`. Negative sizes are treated as 0.
  Image(int width, int height, T fill = T{})
      : width_(width > 0 && height > 0 ? width : 0),
        height_(width > 0 && height > 0 ? height : 0),
        pixels_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), fill) {}

  /// A packed copy of the pixels of `view` (which may have any stride).
  [[nodiscard]] static Image copy_of(core::ImageView<const T> view) {
    Image image(view.width(), view.height());
    for (int y = 0; y < image.height_; ++y) {
      const auto src = view.row(y);
      std::copy(src.begin(), src.end(), image.view().row(y).begin());
    }
    return image;
  }

  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }
  [[nodiscard]] core::ImageSize size() const noexcept { return {width_, height_}; }
  [[nodiscard]] bool empty() const noexcept { return pixels_.empty(); }

  /// All pixels, row after row (width * height elements).
  [[nodiscard]] std::span<T> pixels() noexcept { return pixels_; }
  [[nodiscard]] std::span<const T> pixels() const noexcept { return pixels_; }

  /// A view of the whole image, stride == width.
  [[nodiscard]] core::ImageView<T> view() noexcept {
    return {pixels_.data(), width_, height_, width_};
  }
  [[nodiscard]] core::ImageView<const T> view() const noexcept {
    return {pixels_.data(), width_, height_, width_};
  }

  /// Pixel (x, y). Precondition: 0 <= x < width, 0 <= y < height.
  [[nodiscard]] T& operator()(int x, int y) noexcept { return pixels_[index(x, y)]; }
  [[nodiscard]] const T& operator()(int x, int y) const noexcept { return pixels_[index(x, y)]; }

  /// Same size and the same pixels.
  friend bool operator==(const Image&, const Image&) = default;

 private:
  [[nodiscard]] std::size_t index(int x, int y) const noexcept {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(x);
  }

  int width_ = 0;
  int height_ = 0;
  std::vector<T> pixels_;
};

/// 8-bit grey image (0 = black, 255 = white, or raw sample values; see SampleMode).
using Image8 = Image<std::uint8_t>;
/// 16-bit grey image (0..65535, or raw sample values; see SampleMode).
using Image16 = Image<std::uint16_t>;
/// 8-bit RGB colour image.
using ImageRgb8 = Image<Rgb8>;

}  // namespace marvel::imageio
