// Rigid floor-plane transforms (x, y, theta): recognition's transform (thesis 5, App. A), robot
// poses, and bringing a data set into a model's frame for the update (7, App. B).
#pragma once

#include <cmath>

namespace marvel::core {

/// A rigid transform of the floor plane: p' = R(theta) p + (x, y), R the counterclockwise
/// rotation. Feet and radians. Used with two meanings, always named at the use:
/// - `model_to_data`: maps model points into the data frame (the transform of Appendix A);
/// - a pose: maps points of a robot (data) frame into a room (model) frame; (x, y) is then the
///   robot's position in that frame and theta the rotation of its axes (its forward direction,
///   the data frame's +y axis, is R(theta) (0, 1)).
struct Transform2 {
  double x_ft = 0.0;
  double y_ft = 0.0;
  double theta_rad = 0.0;
};

struct Point2 {
  double x_ft = 0.0;
  double y_ft = 0.0;
};

/// `t` applied to `p`.
[[nodiscard]] inline Point2 apply(const Transform2& t, Point2 p) noexcept {
  const double c = std::cos(t.theta_rad);
  const double s = std::sin(t.theta_rad);
  return {c * p.x_ft - s * p.y_ft + t.x_ft, s * p.x_ft + c * p.y_ft + t.y_ft};
}

/// The transform undoing `t`.
[[nodiscard]] inline Transform2 inverse(const Transform2& t) noexcept {
  const double c = std::cos(t.theta_rad);
  const double s = std::sin(t.theta_rad);
  return {-(c * t.x_ft + s * t.y_ft), -(-s * t.x_ft + c * t.y_ft), -t.theta_rad};
}

/// `a` after `b`: compose(a, b) applied to p is a(b(p)).
[[nodiscard]] inline Transform2 compose(const Transform2& a, const Transform2& b) noexcept {
  const Point2 o = apply(a, {b.x_ft, b.y_ft});
  return {o.x_ft, o.y_ft, a.theta_rad + b.theta_rad};
}

/// `angle_rad` wrapped into (-pi, pi].
[[nodiscard]] inline double wrap_angle(double angle_rad) noexcept {
  constexpr double kPi = 3.14159265358979323846;
  double a = std::remainder(angle_rad, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

/// How far apart two poses (or two transforms of the same meaning) are.
struct PoseDifference {
  double distance_ft = 0.0;  ///< Between the translations.
  double angle_rad = 0.0;    ///< |wrapped rotation difference|, in [0, pi].
};

/// The difference between `a` and `b`, e.g. an estimated and a true pose.
[[nodiscard]] inline PoseDifference pose_difference(const Transform2& a,
                                                    const Transform2& b) noexcept {
  return {std::hypot(a.x_ft - b.x_ft, a.y_ft - b.y_ft),
          std::fabs(wrap_angle(a.theta_rad - b.theta_rad))};
}

}  // namespace marvel::core
