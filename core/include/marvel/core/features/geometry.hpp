// Stereo geometry (thesis 2.3.1-2.3.3): Eq. 2.1-2.3, the pinhole inverse, per-point bounds.
#pragma once

#include <cstdint>

#include "marvel/core/error.hpp"
#include "marvel/core/rig.hpp"

namespace marvel::core::features {

/// Millimetres per foot (exact).
inline constexpr double kMmPerFoot = 304.8;

/// A point of the robot-centred world frame (2.2.1, 2.3.1), in millimetres: origin on the floor
/// directly beneath the left camera's focal point (the rotation axis), x to the right, y forward
/// (the depth d of Eq. 2.1), z up (z = 0 is the floor plane).
struct RobotPoint {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double z_mm = 0.0;
};

/// A left-image measurement: pixel coordinates of the processing image (x to the right, y down,
/// sub-pixel allowed) and the disparity of stereo_types.hpp,
///   disparity_px = (x_left - cx_left) - (x_right - cx_right)  (> 0 in front of the rig).
struct ImageMeasurement {
  double x_left_px = 0.0;
  double y_px = 0.0;
  double disparity_px = 0.0;
};

/// Axis-aligned bounds of where a measured point can lie (2.3.3), robot frame, millimetres.
struct PointBounds {
  RobotPoint min;
  RobotPoint max;
};

/// How the discretisation bounds of a point are formed (2.3.3, Table 2.1).
enum class UncertaintyModel : std::uint8_t {
  /// What Table 2.1 does (reproduced to its printed three decimals, see the tests):
  ///  y: the depths d(disparity + 1 px) and d(disparity - 1 px) (Eq. 2.1);
  ///  x: Eq. 2.2 at the measured depth with the column moved by -/+ 0.5 px;
  ///  z: Eq. 2.3 with the row moved 0.5 px up at the near depth and 0.5 px down at the far depth
  ///     (the min and max of those two values).
  thesis_table_2_1,
  /// The full box: min/max of Eq. 2.1-2.3 over all eight combinations of column -/+ 0.5 px,
  /// row -/+ 0.5 px and disparity -/+ 1 px. Contains the thesis bounds.
  discretisation_box,
};

/// Parameters of the 3-D geometry stage (thesis 2.3.3).
struct GeometryParams {
  /// Disparity uncertainty: each image's edge position is known to +-0.5 px, so the disparity
  /// to +-1 px (2.3.3).
  double disparity_uncertainty_px = 1.0;
  /// Uncertainty of the left-image position (column and row) used for x and z: +-0.5 px (2.3.3).
  double image_position_uncertainty_px = 0.5;
  /// Disparities at or below this are treated as "at infinity" when forming the far bound
  /// (disparity - uncertainty); the far bound is then placed at max_range_mm.
  double min_disparity_px = 0.05;
  /// Far limit of the depth bounds when the far disparity is not positive (not in the thesis;
  /// 100 ft, beyond any room).
  double max_range_mm = 100.0 * kMmPerFoot;
  UncertaintyModel model = UncertaintyModel::thesis_table_2_1;
};

/// Whether the rig's values are usable (positive, finite f, b, w, h; finite centres and height).
[[nodiscard]] bool rig_is_valid(const StereoRig& rig) noexcept;

/// Eq. 2.1-2.3 with the calibrated image centres: alpha = x_left - cx_left,
/// gamma = cy_left - y (positive up), d = f b / (w disparity), x = w alpha d / f,
/// z = h gamma d / f + h_c. Errors: invalid_argument for an unusable rig or a disparity <= 0,
/// numeric_failure for a non-finite input.
[[nodiscard]] Result<RobotPoint> to_robot(const StereoRig& rig, const ImageMeasurement& m) noexcept;

/// The pinhole model of the rig, the inverse of to_robot: where a robot-frame point appears in
/// the left image and with which disparity. Errors: invalid_argument if the rig is unusable or
/// the point is not in front of the rig (y_mm <= 0), numeric_failure for a non-finite input.
[[nodiscard]] Result<ImageMeasurement> project(const StereoRig& rig, const RobotPoint& p) noexcept;

/// Discretisation bounds of the point measured as `m` (2.3.3). Errors as to_robot.
[[nodiscard]] Result<PointBounds> uncertainty(const StereoRig& rig, const ImageMeasurement& m,
                                              const GeometryParams& params = {}) noexcept;

/// Bearing of a left-image column, degrees, positive to the right of the optical axis:
/// atan(w (x - cx_left) / f). A rotation of the rig about the left focal point by theta
/// (positive counter-clockwise seen from above) adds theta to the bearing of every feature.
[[nodiscard]] double column_bearing_deg(const StereoRig& rig, double x_left_px) noexcept;

}  // namespace marvel::core::features
