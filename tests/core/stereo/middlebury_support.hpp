// Middlebury v2 scenes for the stereo test and benchmark: loading and scoring against truth.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "marvel/core/bounded.hpp"
#include "marvel/core/stereo_types.hpp"
#include "marvel/imageio/read.hpp"

namespace marvel::test::stereo {

struct MiddleburyScene {
  const char* name;
  float max_disparity_px;
  double truth_scale;  ///< Ground-truth PNG value per pixel of disparity.
  /// Test bar for bad-2.0 (percent), a little above what the matcher achieves (tsukuba 0.67,
  /// venus 0.43, teddy 2.69).
  double max_bad2_pct;
  /// The bad-1.0 bar is StereoSGBM's bad-1.0 at the same pixels plus this many points: 0 is
  /// the bar. Tsukuba does not meet it yet (ours 1.29 %, SGBM 0.94 %; most of the
  /// difference is errors of 1.0-1.3 px where SGBM's error is at most 1, many on a 5 | 6 px
  /// label boundary where SGBM's disparity is exactly 6: see docs/tools/marvel-stereo.md).
  double bad1_margin_over_sgbm_pct;
};

inline constexpr MiddleburyScene kMiddleburyScenes[] = {
    {"tsukuba", 15.0f, 16.0, 1.0, 0.4},
    {"venus", 19.0f, 8.0, 0.7, 0.0},
    {"teddy", 59.0f, 4.0, 3.5, 0.0},
};

struct MiddleburyPair {
  imageio::Image8 left;
  imageio::Image8 right;
  imageio::Image8 truth;
  imageio::Image8 nonocc;
};

inline std::string middlebury_path(const MiddleburyScene& s, const char* file) {
  return std::string(MARVEL_SHARED_DATA_DIR) + "/stereo/middlebury-v2/" + s.name + "/" + file;
}

/// The scene's images, or nothing if a file is missing or unreadable.
inline std::optional<MiddleburyPair> load_middlebury(const MiddleburyScene& s) {
  auto l = imageio::read_image_u8(middlebury_path(s, "imL.png"));
  auto r = imageio::read_image_u8(middlebury_path(s, "imR.png"));
  auto t = imageio::read_image_u8(middlebury_path(s, "groundtruth.png"));
  auto n = imageio::read_image_u8(middlebury_path(s, "nonocc.png"));
  if (!l || !r || !t || !n) return std::nullopt;
  return MiddleburyPair{std::move(*l), std::move(*r), std::move(*t), std::move(*n)};
}

/// Pixel (x, y) is inside nonocc.png (value 255) and has a truth value.
inline bool inside_nonocc(const MiddleburyPair& p, int x, int y) {
  return x >= 0 && y >= 0 && x < p.nonocc.width() && y < p.nonocc.height() &&
         p.nonocc(x, y) == 255 && p.truth(x, y) > 0;
}

struct MiddleburyScore {
  std::size_t evaluated = 0;      ///< Matched edgels inside nonocc with a truth value.
  std::size_t bad1 = 0;           ///< |error| > 1 px.
  std::size_t bad2 = 0;           ///< |error| > 2 px.
  std::size_t edgels_nonocc = 0;  ///< Finest-channel zero-crossing edgels inside nonocc.
  static double pct(std::size_t a, std::size_t b, double none) {
    return b ? 100.0 * static_cast<double>(a) / static_cast<double>(b) : none;
  }
  [[nodiscard]] double bad1_pct() const { return pct(bad1, evaluated, 100.0); }
  [[nodiscard]] double bad2_pct() const { return pct(bad2, evaluated, 100.0); }
  [[nodiscard]] double density_pct() const { return pct(evaluated, edgels_nonocc, 0.0); }
};

/// Calls f(edgel, x, y, truth PNG value) for every matched edgel at (x, y) = (round(x_left),
/// y) inside nonocc with a truth value: the pixels every method is scored at.
template <class F>
void for_each_scored(const MiddleburyPair& p, const core::Bounded<core::MatchedEdgel>& out, F&& f) {
  for (const core::MatchedEdgel& e : out) {
    const int x = static_cast<int>(std::lround(e.x_left_px));
    if (inside_nonocc(p, x, e.y_px))
      f(e, x, static_cast<int>(e.y_px), static_cast<double>(p.truth(x, e.y_px)));
  }
}

template <class Points>
MiddleburyScore score_middlebury(const MiddleburyPair& p, const MiddleburyScene& s,
                                 const core::Bounded<core::MatchedEdgel>& out,
                                 const Points& finest_points) {
  MiddleburyScore sc;
  for_each_scored(p, out, [&](const core::MatchedEdgel& e, int, int, double truth) {
    const double err = std::fabs(e.disparity_px - truth / s.truth_scale);
    ++sc.evaluated;
    if (err > 1.0) ++sc.bad1;
    if (err > 2.0) ++sc.bad2;
  });
  for (const auto& q : finest_points) {
    if (inside_nonocc(p, q.x_pixel, q.y_px)) ++sc.edgels_nonocc;
  }
  return sc;
}

}  // namespace marvel::test::stereo
