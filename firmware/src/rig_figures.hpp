// Figures derived from the stereo rig for the boot report: field of view and depth resolution.
#pragma once

#include "marvel/core/rig.hpp"

namespace marvel::firmware {

/// Angular field of view of one camera over the processing image.
struct FieldOfView {
  double horizontal_deg = 0.0;
  double vertical_deg = 0.0;
  double diagonal_deg = 0.0;
};

[[nodiscard]] FieldOfView field_of_view(const core::StereoRig& rig) noexcept;

/// Eq. 2.1: distance d = f b / (w delta) in mm of a point at disparity `disparity_px` (> 0).
[[nodiscard]] double depth_mm(const core::StereoRig& rig, double disparity_px) noexcept;

/// Table 2.1: the distance range of a point whose disparity is known to +-1 pixel.
struct DepthUncertainty {
  double distance_mm = 0.0;   ///< True distance.
  double disparity_px = 0.0;  ///< Its disparity, f b / (w d).
  double min_mm = 0.0;        ///< Distance at disparity + 1 px.
  double max_mm = 0.0;        ///< Distance at disparity - 1 px; +infinity when disparity <= 1.
};

/// For a point centred between the cameras at `distance_mm` (> 0) in front of the rig.
[[nodiscard]] DepthUncertainty depth_uncertainty(const core::StereoRig& rig,
                                                 double distance_mm) noexcept;

}  // namespace marvel::firmware
