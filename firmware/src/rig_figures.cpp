// Field of view and depth resolution of a stereo rig (thesis Eq. 2.1, Table 2.1).
#include "rig_figures.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace marvel::firmware {
namespace {

double full_angle_deg(double half_extent_mm, double focal_length_mm) noexcept {
  return 2.0 * std::atan(half_extent_mm / focal_length_mm) * 180.0 / std::numbers::pi;
}

}  // namespace

FieldOfView field_of_view(const core::StereoRig& rig) noexcept {
  const double half_width_mm = 0.5 * rig.image.width * rig.pixel_width_mm;
  const double half_height_mm = 0.5 * rig.image.height * rig.pixel_height_mm;
  return {
      .horizontal_deg = full_angle_deg(half_width_mm, rig.focal_length_mm),
      .vertical_deg = full_angle_deg(half_height_mm, rig.focal_length_mm),
      .diagonal_deg =
          full_angle_deg(std::hypot(half_width_mm, half_height_mm), rig.focal_length_mm),
  };
}

double depth_mm(const core::StereoRig& rig, double disparity_px) noexcept {
  return rig.focal_length_mm * rig.baseline_mm / (rig.pixel_width_mm * disparity_px);
}

DepthUncertainty depth_uncertainty(const core::StereoRig& rig, double distance_mm) noexcept {
  const double disparity_px =
      rig.focal_length_mm * rig.baseline_mm / (rig.pixel_width_mm * distance_mm);
  return {
      .distance_mm = distance_mm,
      .disparity_px = disparity_px,
      .min_mm = depth_mm(rig, disparity_px + 1.0),
      .max_mm = disparity_px > 1.0 ? depth_mm(rig, disparity_px - 1.0)
                                   : std::numeric_limits<double>::infinity(),
  };
}

}  // namespace marvel::firmware
