// Test helper: the thesis' stereo rig (2.3.2) as a StereoRig, and a few unit conversions.
#pragma once

#include "marvel/core/features/geometry.hpp"
#include "marvel/core/rig.hpp"

namespace marvel::test {

inline constexpr double kMmPerInch = 25.4;

/// The rig of Section 2.3.2: 8.5 mm lenses, 4 in baseline, 288x227 averaged images with
/// 0.0276 x 0.0268 mm pixels, optical axes 44 5/8 in above the floor. Image centres are
/// placed off the geometric centre on purpose so that tests exercise them.
inline core::StereoRig thesis_rig(double pixel_width_mm = 0.0276) {
  core::StereoRig rig;
  rig.image = {288, 227};
  rig.pixel_width_mm = pixel_width_mm;
  rig.pixel_height_mm = 0.0268;
  rig.focal_length_mm = 8.5;
  rig.baseline_mm = 4.0 * kMmPerInch;
  rig.camera_height_mm = 44.625 * kMmPerInch;
  rig.left_centre = {141.3, 112.6};
  rig.right_centre = {146.9, 112.6};  // same row: epipolar rig
  return rig;
}

inline double ft(double mm) { return mm / core::features::kMmPerFoot; }
inline double mm(double ft) { return ft * core::features::kMmPerFoot; }

}  // namespace marvel::test
