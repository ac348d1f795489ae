// Procedural surface textures: speckle, wood grain, stripes, text, books, drawers, tiles, windows.
#include "texture.hpp"

#include <algorithm>
#include <cmath>

namespace marvel::sim::world::detail {
namespace {

inline std::uint64_t hash3(std::int64_t a, std::int64_t b, std::uint64_t seed) {
  std::uint64_t h = seed ^ (static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ULL);
  h ^= static_cast<std::uint64_t>(b) * 0xC2B2AE3D27D4EB4FULL;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 29;
  h *= 0x94D049BB133111EBULL;
  h ^= h >> 32;
  return h;
}

/// Uniform in [0, 1) from a lattice point.
inline double hash01(std::int64_t a, std::int64_t b, std::uint64_t seed) {
  return static_cast<double>(hash3(a, b, seed) >> 11) * 0x1.0p-53;
}

inline std::int64_t ifloor(double x) { return static_cast<std::int64_t>(std::floor(x)); }

/// Smooth value noise in [-1, 1] with unit lattice spacing.
double value_noise(double x, double y, std::uint64_t seed) {
  const std::int64_t ix = ifloor(x), iy = ifloor(y);
  const double fx = x - static_cast<double>(ix), fy = y - static_cast<double>(iy);
  const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const double a = hash01(ix, iy, seed), b = hash01(ix + 1, iy, seed);
  const double c = hash01(ix, iy + 1, seed), d = hash01(ix + 1, iy + 1, seed);
  const double top = a + (b - a) * sx, bottom = c + (d - c) * sx;
  return 2.0 * (top + (bottom - top) * sy) - 1.0;
}

double speckle(double u, double v, double scale, std::uint64_t seed) {
  return 0.65 * value_noise(u / scale, v / scale, seed) +
         0.35 * value_noise(2.3 * u / scale, 2.3 * v / scale, seed + 17);
}

double frac(double x) { return x - std::floor(x); }

/// Book spines on shelves; returns an albedo.
double books(const Surface& s, double u, double v, double w, double h, std::uint64_t seed) {
  constexpr double kBoard = 0.07;
  const double board = s.grey;
  if (u < kBoard || u > w - kBoard || v < 0.25 || v > h - kBoard) {
    return board * (1.0 + 0.1 * value_noise(u * 3, v * 0.5, seed + 5));
  }
  const double spacing = std::max(0.3, s.scale_ft);
  const double vv = v - 0.25;
  const std::int64_t shelf = ifloor(vv / spacing);
  const double fv = vv - static_cast<double>(shelf) * spacing;
  if (fv < kBoard) return board * 0.95;
  // Spines of random widths 0.05..0.23 ft, laid out left to right within 1 ft groups.
  constexpr double kGroup = 1.0;
  const double uu = u - kBoard;
  const std::int64_t g = ifloor(uu / kGroup);
  const double in_group = uu - static_cast<double>(g) * kGroup;
  double start = 0.0;
  std::int64_t k = g * 64;
  for (int i = 0; i < 40; ++i, ++k) {
    const double r = hash01(k, shelf, seed + 1);
    const double width = 0.05 + 0.18 * r * r;
    if (in_group < start + width) break;
    start += width;
  }
  const double edge = in_group - start;
  const double r1 = hash01(k, shelf, seed + 2), r2 = hash01(k, shelf, seed + 3);
  const double back = 0.25 * board;
  if (r1 < 0.06) return back;  // a gap on the shelf
  const double book_h = (0.55 + 0.4 * r2) * (spacing - kBoard);
  if (fv - kBoard > book_h) return back;
  double grey = 35.0 + 190.0 * hash01(k, shelf, seed + 4);
  grey = board + (grey - board) * (0.4 + 0.6 * s.contrast);
  // A title label band on some spines, and a dark line at the spine edge.
  const double rel = (fv - kBoard) / book_h;
  if (r2 > 0.4 && rel > 0.6 && rel < 0.72) grey = grey > 120 ? grey - 70 : grey + 70;
  if (edge < 0.012) grey *= 0.55;
  return grey;
}

double panel(const Surface& s, double u, double v, double w, std::uint64_t seed) {
  const double base = s.grey * (1.0 + 0.05 * speckle(u, v, 0.1, seed));
  const double drawer = std::max(0.2, s.scale_ft);
  const double fv = frac(v / drawer) * drawer;
  if (fv < 0.035 || u < 0.03 || u > w - 0.03) return base * (1.0 - 0.75 * s.contrast - 0.1);
  const double du = std::abs(u - w / 2);
  if (du < 0.25 && fv > drawer * 0.72 && fv < drawer * 0.8) return base * (1.0 - s.contrast);
  if (du < 0.12 && fv > drawer * 0.45 && fv < drawer * 0.6) return base * (1.0 + 0.4 * s.contrast);
  return base;
}

double text(const Surface& s, double u, double v, double w, double h, std::uint64_t seed) {
  const double paper = s.grey;
  const double margin = std::min(0.15, 0.1 * std::min(w, h));
  if (u < margin || u > w - margin || v < margin || v > h - margin) return paper;
  const double line = std::max(0.02, s.scale_ft);
  const std::int64_t li = ifloor(v / line);
  const double fv = frac(v / line);
  if (fv < 0.3 || fv > 0.75) return paper;
  if (hash01(li, -1, seed) < 0.15) return paper;  // blank line
  const double word = 0.45 * line * 4.0;
  const std::int64_t wi = ifloor(u / word);
  const double fu = frac(u / word);
  const double len = 0.5 + 0.45 * hash01(wi, li, seed + 9);
  if (fu > len) return paper;
  const std::int64_t ci = ifloor(u / (0.12 * line * 4.0 / 3.0));
  if (hash01(ci, li, seed + 11) < 0.25) return paper;
  return paper * (1.0 - s.contrast);
}

}  // namespace

double texture_albedo(const Surface& s, double u, double v, double face_w, double face_h,
                      std::uint64_t seed) {
  const double base = (s.split_ft > 0 && v < s.split_ft) ? s.grey2 : s.grey;
  const double c = s.contrast;
  const double sc = s.scale_ft;
  switch (s.texture) {
    case TextureKind::none: return base;
    case TextureKind::speckle: return base * (1.0 + c * speckle(u, v, sc, seed));
    case TextureKind::grain: {
      const double n = value_noise(u / sc, v / (8 * sc), seed) +
                       0.5 * value_noise(3 * u / sc, v / (4 * sc), seed + 3);
      return base * (1.0 + c * std::clamp(n, -1.0, 1.0));
    }
    case TextureKind::stripes:
      return base *
             (1.0 + c * (frac(u / sc) < 0.5 ? 1.0 : -1.0) + 0.03 * speckle(u, v, 0.05, seed));
    case TextureKind::stripes_h:
      return base *
             (1.0 + c * (frac(v / sc) < 0.5 ? 1.0 : -1.0) + 0.03 * speckle(u, v, 0.05, seed));
    case TextureKind::text:
      return text(s, u, v, face_w, face_h, seed) * (1.0 + 0.03 * speckle(u, v, 0.1, seed + 1));
    case TextureKind::books: return books(s, u, v, face_w, face_h, seed);
    case TextureKind::panel: return panel(s, u, v, face_w, seed);
    case TextureKind::tiles: {
      const double gu = frac(u / sc), gv = frac(v / sc);
      const double grout = 0.025 / sc;
      if (gu < grout || gv < grout) return base * 0.7;
      const double tile = hash01(ifloor(u / sc), ifloor(v / sc), seed) - 0.5;
      return base * (1.0 + c * tile + 0.6 * c * speckle(u, v, 0.12, seed + 7));
    }
    case TextureKind::mullions: {
      const double bar = 0.1 / sc;
      const double gu = frac(u / sc);
      const double gv = frac(v / sc);
      if (gu < bar || gv < bar * 0.8) return base * (1.0 - 0.8 * c);
      // Sky brighter at the top, a darker band of buildings at the bottom.
      const double rel = face_h > 0 ? v / face_h : 0.5;
      const double outside = rel < 0.35 ? 0.75 + 0.1 * value_noise(u * 0.8, 0, seed) : 1.0;
      return base * outside * (1.0 - 0.05 * rel);
    }
  }
  return base;
}

}  // namespace marvel::sim::world::detail
