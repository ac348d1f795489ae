// Geometry of the stereo rig (thesis Section 2.3.1-2.3.2), as the core's stereo stages see it.
#pragma once

#include "marvel/core/image.hpp"

namespace marvel::core {

/// Optical centre of one camera in processing-image pixels (x to the right, y down).
struct ImageCentre {
  double x_px = 0.0;
  double y_px = 0.0;
};

/// A horizontal epipolar stereo rig: parallel optical axes, coplanar image planes, the left
/// focal point on the rotation axis (the z axis of the robot frame). Lengths in millimetres.
struct StereoRig {
  ImageSize image;                ///< Processing image size (after any averaging).
  double pixel_width_mm = 0.0;    ///< w in Eq. 2.1-2.2: horizontal pixel spacing.
  double pixel_height_mm = 0.0;   ///< h in Eq. 2.3: vertical pixel spacing.
  double focal_length_mm = 0.0;   ///< f.
  double baseline_mm = 0.0;       ///< b: separation of the optical axes.
  double camera_height_mm = 0.0;  ///< h_c: height of the optical axes above the floor.
  ImageCentre left_centre;        ///< Calibrated image centres (Section 2.4).
  ImageCentre right_centre;
};

}  // namespace marvel::core
