// Synthetic stereo scenes for the stereo tests and benchmark: textures, planes, known truth.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "marvel/core/image.hpp"

namespace marvel::test::stereo {

/// Deterministic 32-bit generator (xorshift), so the synthetic images are the same everywhere.
class Rng {
 public:
  explicit Rng(std::uint32_t seed) : state_(seed == 0 ? 0x9E3779B9u : seed) {}
  std::uint32_t next() {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 17;
    state_ ^= state_ << 5;
    return state_;
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 8) / 16777216.0; }

 private:
  std::uint32_t state_;
};

/// An owned 8-bit image (packed) with a core view.
struct TestImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
  TestImage(int w, int h, std::uint8_t fill = 0)
      : width(w),
        height(h),
        pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), fill) {}
  std::uint8_t& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
  [[nodiscard]] core::ConstImageU8 view() const {
    return core::ConstImageU8(pixels.data(), width, height, width);
  }
};

/// A random-dot texture on a surface: value at continuous surface coordinate (u, row y),
/// piecewise constant random dots of `dot_px` pixels, box-filtered over one pixel so shifted
/// renderings are consistent to sub-pixel precision.
class DotTexture {
 public:
  DotTexture(std::uint32_t seed, int columns, int rows, double dot_px)
      : columns_(columns),
        rows_(rows),
        dot_px_(dot_px),
        values_(static_cast<std::size_t>(columns) * rows) {
    Rng rng(seed);
    for (auto& v : values_) v = 40.0 + 175.0 * rng.uniform();
  }
  /// Mean of the texture over [u - 0.5, u + 0.5] on row y.
  [[nodiscard]] double sample(double u, int y) const {
    const int ty = std::clamp(static_cast<int>(std::floor(y / dot_px_)), 0, rows_ - 1);
    const double a = (u - 0.5) / dot_px_;
    const double b = (u + 0.5) / dot_px_;
    double sum = 0.0;
    for (int c = static_cast<int>(std::floor(a)); c <= static_cast<int>(std::floor(b)); ++c) {
      const double lo = std::max(a, static_cast<double>(c));
      const double hi = std::min(b, static_cast<double>(c + 1));
      if (hi > lo) sum += (hi - lo) * value(c, ty);
    }
    return sum / (b - a);
  }

 private:
  [[nodiscard]] double value(int c, int r) const {
    const int cc = ((c % columns_) + columns_) % columns_;
    return values_[static_cast<std::size_t>(r) * columns_ + cc];
  }
  int columns_;
  int rows_;
  double dot_px_;
  std::vector<double> values_;
};

inline std::uint8_t to_u8(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

/// A synthetic pair with the true disparity of every left pixel (NaN where the point is not
/// visible in the right image). Disparity convention: x_left - x_right (equal image centres),
/// with the right image optionally shifted down by `right_row_shift` rows.
struct SyntheticPair {
  TestImage left;
  TestImage right;
  std::vector<double> truth;  // per left pixel
  SyntheticPair(int w, int h) : left(w, h), right(w, h), truth(static_cast<std::size_t>(w) * h) {}
  [[nodiscard]] double truth_at(int x, int y) const {
    return truth[static_cast<std::size_t>(y) * left.width + x];
  }
};

/// Layered scene: surfaces are drawn back to front; each surface covers left-image columns
/// [x0, x1) and has disparity d(x_left) = a + b * x_left and its own texture (surface
/// coordinate u = x_left). The right image shows, per pixel, the nearest surface.
struct Surface {
  double x0;
  double x1;
  double a;
  double b;
  std::uint32_t seed;
};

inline SyntheticPair render_layers(int w, int h, const std::vector<Surface>& surfaces,
                                   double dot_px = 4.0, int right_row_shift = 0) {
  SyntheticPair pair(w, h);
  std::vector<DotTexture> textures;
  textures.reserve(surfaces.size());
  for (const Surface& s : surfaces) textures.emplace_back(s.seed, 1024, 512, dot_px);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      // Left: nearest (last drawn, largest disparity at this x) surface covering x.
      int best = -1;
      for (std::size_t i = 0; i < surfaces.size(); ++i) {
        const Surface& s = surfaces[i];
        if (x + 0.5 > s.x0 && x + 0.5 <= s.x1) best = static_cast<int>(i);
      }
      if (best >= 0) {
        pair.left.at(x, y) = to_u8(textures[static_cast<std::size_t>(best)].sample(x, y));
        pair.truth[static_cast<std::size_t>(y) * w + x] =
            surfaces[static_cast<std::size_t>(best)].a +
            surfaces[static_cast<std::size_t>(best)].b * x;
      } else {
        pair.left.at(x, y) = 128;
        pair.truth[static_cast<std::size_t>(y) * w + x] = std::nan("");
      }
    }
  }
  // Right pixel xr sees the surface point with x_left - d(x_left) = xr, i.e.
  // x_left = (xr + a) / (1 - b); the nearest (largest-disparity) surface wins.
  for (int yr = 0; yr < h; ++yr) {
    const int y = yr - right_row_shift;  // scene row seen by this right row
    for (int xr = 0; xr < w; ++xr) {
      double best_d = -1e9;
      double value = 128.0;
      for (std::size_t i = 0; i < surfaces.size(); ++i) {
        const Surface& s = surfaces[i];
        const double xl = (xr + s.a) / (1.0 - s.b);
        if (!(xl + 0.5 > s.x0 && xl + 0.5 <= s.x1)) continue;
        const double d = s.a + s.b * xl;
        if (d > best_d) {
          best_d = d;
          value = textures[i].sample(xl, std::clamp(y, 0, h - 1));
        }
      }
      pair.right.at(xr, yr) = to_u8(value);
    }
  }
  // Occlusion: a left point is visible in the right image if no nearer surface covers its
  // right position.
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      double& t = pair.truth[static_cast<std::size_t>(y) * w + x];
      if (std::isnan(t)) continue;
      const double xr = x - t;
      for (const Surface& s : surfaces) {
        const double xl = (xr + s.a) / (1.0 - s.b);
        if (xl + 0.5 > s.x0 && xl + 0.5 <= s.x1 && s.a + s.b * xl > t + 0.5) t = std::nan("");
      }
      if (xr < 0 || xr > w - 1) t = std::nan("");
    }
  }
  return pair;
}

}  // namespace marvel::test::stereo
