// Test helper: synthetic matched edgels of straight 3-D edges seen by a rig (exact or noisy).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "marvel/core/features/geometry.hpp"
#include "marvel/core/rig.hpp"
#include "marvel/core/stereo_types.hpp"

namespace marvel::test {

/// How the synthetic disparities are degraded.
struct EdgelNoise {
  double disparity_step_px = 0.0;  ///< Quantise disparities to this step (0: exact).
};

/// Appends the matched left edgels of the 3-D segment a-b (robot frame, mm) as the matcher would
/// emit them: one edgel per image row the segment crosses, in row order, all with contour id
/// `contour`. Positions are exact on the projected (disparity-space) line at each integer row.
inline void append_edge(const core::StereoRig& rig, core::features::RobotPoint a,
                        core::features::RobotPoint b, std::uint32_t contour,
                        std::vector<core::MatchedEdgel>& out, EdgelNoise noise = {},
                        core::EdgeSign sign = core::EdgeSign::positive) {
  const auto ma = core::features::project(rig, a);
  const auto mb = core::features::project(rig, b);
  if (!ma || !mb) return;
  const double ya = ma->y_px;
  const double yb = mb->y_px;
  const int step = yb >= ya ? 1 : -1;
  const int first = static_cast<int>(step > 0 ? std::ceil(ya) : std::floor(ya));
  const int last = static_cast<int>(step > 0 ? std::floor(yb) : std::ceil(yb));
  for (int row = first; step > 0 ? row <= last : row >= last; row += step) {
    const double t = (row - ya) / (yb - ya);
    const double x = ma->x_left_px + t * (mb->x_left_px - ma->x_left_px);
    double d = ma->disparity_px + t * (mb->disparity_px - ma->disparity_px);
    if (noise.disparity_step_px > 0.0) {
      d = std::round(d / noise.disparity_step_px) * noise.disparity_step_px;
    }
    core::MatchedEdgel e;
    e.x_left_px = static_cast<float>(x);
    e.y_px = static_cast<std::int16_t>(row);
    e.disparity_px = static_cast<float>(d);
    e.contour = contour;
    e.sign = sign;
    out.push_back(e);
  }
}

/// Appends the edgels of a polyline a-b-c as one contour (b shared once).
inline void append_corner(const core::StereoRig& rig, core::features::RobotPoint a,
                          core::features::RobotPoint b, core::features::RobotPoint c,
                          std::uint32_t contour, std::vector<core::MatchedEdgel>& out) {
  // A horizontal-ish part crosses few rows; sample it by columns instead.
  const auto ma = core::features::project(rig, a);
  const auto mb = core::features::project(rig, b);
  if (ma && mb) {
    const int n = static_cast<int>(std::abs(mb->x_left_px - ma->x_left_px));
    for (int i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / n;
      core::MatchedEdgel e;
      e.x_left_px = static_cast<float>(ma->x_left_px + t * (mb->x_left_px - ma->x_left_px));
      e.y_px = static_cast<std::int16_t>(std::lround(ma->y_px + t * (mb->y_px - ma->y_px)));
      e.disparity_px =
          static_cast<float>(ma->disparity_px + t * (mb->disparity_px - ma->disparity_px));
      e.contour = contour;
      out.push_back(e);
    }
  }
  append_edge(rig, b, c, contour, out);
}

}  // namespace marvel::test
