// Internal: angle arithmetic of the replay devices (degrees, modulo 360).
#pragma once

#include <cmath>

namespace marvel::sim::detail {

/// `angle_deg` taken modulo 360 into [0, 360).
[[nodiscard]] inline double wrap_deg(double angle_deg) noexcept {
  double w = std::fmod(angle_deg, 360.0);
  if (w < 0.0) w += 360.0;
  return w >= 360.0 ? 0.0 : w;
}

/// The signed shortest rotation from `from_deg` to `to_deg`, in [-180, 180].
[[nodiscard]] inline double shortest_deg(double from_deg, double to_deg) noexcept {
  return std::remainder(to_deg - from_deg, 360.0);
}

}  // namespace marvel::sim::detail
