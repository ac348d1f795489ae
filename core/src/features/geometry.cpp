// Stereo geometry (thesis Eq. 2.1-2.3) and discretisation bounds (2.3.3, Table 2.1).
#include "marvel/core/features/geometry.hpp"

#include <cmath>

namespace marvel::core::features {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool finite(double v) noexcept { return std::isfinite(v); }

// Eq. 2.1-2.3 on centred coordinates; the caller has checked disparity_px > 0.
RobotPoint centred_to_robot(const StereoRig& rig, double alpha_px, double gamma_px,
                            double disparity_px) noexcept {
  const double d_mm = rig.focal_length_mm * rig.baseline_mm / (rig.pixel_width_mm * disparity_px);
  return RobotPoint{
      .x_mm = rig.pixel_width_mm * alpha_px * d_mm / rig.focal_length_mm,
      .y_mm = d_mm,
      .z_mm = rig.pixel_height_mm * gamma_px * d_mm / rig.focal_length_mm + rig.camera_height_mm,
  };
}

// Depth (Eq. 2.1) for a disparity, or the far limit when the disparity is not usable.
double depth_mm(const StereoRig& rig, double disparity_px, const GeometryParams& params) noexcept {
  if (disparity_px <= params.min_disparity_px) return params.max_range_mm;
  const double d = rig.focal_length_mm * rig.baseline_mm / (rig.pixel_width_mm * disparity_px);
  return d < params.max_range_mm ? d : params.max_range_mm;
}

void widen(PointBounds& b, const RobotPoint& p) noexcept {
  if (p.x_mm < b.min.x_mm) b.min.x_mm = p.x_mm;
  if (p.y_mm < b.min.y_mm) b.min.y_mm = p.y_mm;
  if (p.z_mm < b.min.z_mm) b.min.z_mm = p.z_mm;
  if (p.x_mm > b.max.x_mm) b.max.x_mm = p.x_mm;
  if (p.y_mm > b.max.y_mm) b.max.y_mm = p.y_mm;
  if (p.z_mm > b.max.z_mm) b.max.z_mm = p.z_mm;
}

Result<void> check_measurement(const StereoRig& rig, const ImageMeasurement& m) noexcept {
  if (!rig_is_valid(rig)) return std::unexpected(Error::invalid_argument);
  if (!finite(m.x_left_px) || !finite(m.y_px) || !finite(m.disparity_px)) {
    return std::unexpected(Error::numeric_failure);
  }
  if (m.disparity_px <= 0.0) return std::unexpected(Error::invalid_argument);
  return {};
}

}  // namespace

bool rig_is_valid(const StereoRig& rig) noexcept {
  const auto positive = [](double v) { return finite(v) && v > 0.0; };
  return positive(rig.focal_length_mm) && positive(rig.baseline_mm) &&
         positive(rig.pixel_width_mm) && positive(rig.pixel_height_mm) &&
         finite(rig.camera_height_mm) && finite(rig.left_centre.x_px) &&
         finite(rig.left_centre.y_px) && finite(rig.right_centre.x_px) &&
         finite(rig.right_centre.y_px);
}

Result<RobotPoint> to_robot(const StereoRig& rig, const ImageMeasurement& m) noexcept {
  if (auto ok = check_measurement(rig, m); !ok) return std::unexpected(ok.error());
  return centred_to_robot(rig, m.x_left_px - rig.left_centre.x_px, rig.left_centre.y_px - m.y_px,
                          m.disparity_px);
}

Result<ImageMeasurement> project(const StereoRig& rig, const RobotPoint& p) noexcept {
  if (!rig_is_valid(rig)) return std::unexpected(Error::invalid_argument);
  if (!finite(p.x_mm) || !finite(p.y_mm) || !finite(p.z_mm)) {
    return std::unexpected(Error::numeric_failure);
  }
  if (p.y_mm <= 0.0) return std::unexpected(Error::invalid_argument);
  const double f = rig.focal_length_mm;
  return ImageMeasurement{
      .x_left_px = rig.left_centre.x_px + f * p.x_mm / (rig.pixel_width_mm * p.y_mm),
      .y_px = rig.left_centre.y_px -
              f * (p.z_mm - rig.camera_height_mm) / (rig.pixel_height_mm * p.y_mm),
      .disparity_px = f * rig.baseline_mm / (rig.pixel_width_mm * p.y_mm),
  };
}

Result<PointBounds> uncertainty(const StereoRig& rig, const ImageMeasurement& m,
                                const GeometryParams& params) noexcept {
  if (auto ok = check_measurement(rig, m); !ok) return std::unexpected(ok.error());
  const double alpha = m.x_left_px - rig.left_centre.x_px;
  const double gamma = rig.left_centre.y_px - m.y_px;
  const double du = params.disparity_uncertainty_px;
  const double pu = params.image_position_uncertainty_px;
  const double f = rig.focal_length_mm;
  const double d_mm = depth_mm(rig, m.disparity_px, params);
  const double d_near_mm = depth_mm(rig, m.disparity_px + du, params);
  const double d_far_mm = depth_mm(rig, m.disparity_px - du, params);

  const auto at = [&](double a, double g, double d) {
    return RobotPoint{rig.pixel_width_mm * a * d / f, d,
                      rig.pixel_height_mm * g * d / f + rig.camera_height_mm};
  };
  PointBounds b{at(alpha, gamma, d_mm), at(alpha, gamma, d_mm)};
  if (params.model == UncertaintyModel::thesis_table_2_1) {
    // Table 2.1: x at the measured depth with the column -/+ 0.5 px; y from disparity +-1 px;
    // z from (row 0.5 px up, near depth) and (row 0.5 px down, far depth).
    const RobotPoint x_lo = at(alpha - pu, gamma, d_mm);
    const RobotPoint x_hi = at(alpha + pu, gamma, d_mm);
    const RobotPoint z_a = at(alpha, gamma + pu, d_near_mm);
    const RobotPoint z_b = at(alpha, gamma - pu, d_far_mm);
    b.min.x_mm = x_lo.x_mm < x_hi.x_mm ? x_lo.x_mm : x_hi.x_mm;
    b.max.x_mm = x_lo.x_mm < x_hi.x_mm ? x_hi.x_mm : x_lo.x_mm;
    b.min.y_mm = d_near_mm;
    b.max.y_mm = d_far_mm;
    b.min.z_mm = z_a.z_mm < z_b.z_mm ? z_a.z_mm : z_b.z_mm;
    b.max.z_mm = z_a.z_mm < z_b.z_mm ? z_b.z_mm : z_a.z_mm;
    return b;
  }
  for (int corner = 0; corner < 8; ++corner) {
    const double a = alpha + ((corner & 1) != 0 ? pu : -pu);
    const double g = gamma + ((corner & 2) != 0 ? pu : -pu);
    const double d = (corner & 4) != 0 ? d_far_mm : d_near_mm;
    widen(b, at(a, g, d));
  }
  return b;
}

double column_bearing_deg(const StereoRig& rig, double x_left_px) noexcept {
  return std::atan(rig.pixel_width_mm * (x_left_px - rig.left_centre.x_px) / rig.focal_length_mm) *
         (180.0 / kPi);
}

}  // namespace marvel::core::features
