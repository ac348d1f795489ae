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
  /// Test bars (percent), set a little above what the matcher achieved when written
  /// (tsukuba 8.4 / 4.5 / 66, venus 4.4 / 2.1 / 58, teddy 17.3 / 13.6 / 51).
  double max_bad1_pct;
  double max_bad2_pct;
  double min_density_pct;
};

inline constexpr MiddleburyScene kMiddleburyScenes[] = {
    {"tsukuba", 15.0f, 16.0, 10.0, 6.0, 55.0},
    {"venus", 19.0f, 8.0, 6.0, 3.5, 50.0},
    {"teddy", 59.0f, 4.0, 19.0, 15.0, 45.0},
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

template <class Points>
MiddleburyScore score_middlebury(const MiddleburyPair& p, const MiddleburyScene& s,
                                 const core::Bounded<core::MatchedEdgel>& out,
                                 const Points& finest_points) {
  MiddleburyScore sc;
  const auto inside = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < p.nonocc.width() && y < p.nonocc.height() &&
           p.nonocc(x, y) == 255 && p.truth(x, y) > 0;
  };
  for (const core::MatchedEdgel& e : out) {
    const int x = static_cast<int>(std::lround(e.x_left_px));
    if (!inside(x, e.y_px)) continue;
    const double err = std::fabs(e.disparity_px - p.truth(x, e.y_px) / s.truth_scale);
    ++sc.evaluated;
    if (err > 1.0) ++sc.bad1;
    if (err > 2.0) ++sc.bad2;
  }
  for (const auto& q : finest_points) {
    if (inside(q.x_pixel, q.y_px)) ++sc.edgels_nonocc;
  }
  return sc;
}

}  // namespace marvel::test::stereo
