// Records passed between the core's stereo stages: edge points, contours and matched edgels.
#pragma once

#include <cstdint>

namespace marvel::core {

/// Contrast class of a zero crossing (thesis 3.1, 3.3): the sign of the LoG response change
/// across the crossing along the row (positive: dark-to-bright from left to right), or
/// horizontal when the crossing runs along the row (its gradient is mostly vertical), which
/// horizontal matching cannot localise.
enum class EdgeSign : std::uint8_t { positive, negative, horizontal };

/// One zero-crossing point of an image at one filter scale. Coordinates in pixels of the
/// processing image, x to the right, y down; x_px may be sub-pixel (2.3.3).
struct EdgePoint {
  float x_px = 0.0f;
  std::int16_t y_px = 0;
  EdgeSign sign = EdgeSign::positive;
  std::uint8_t scale = 0;     ///< Filter index, 0 = coarsest.
  float strength = 0.0f;      ///< Slope of the filter response across the crossing (>= 0).
  std::uint32_t contour = 0;  ///< Index of the contour it was linked into.
  std::int16_t x_pixel = 0;   ///< Column of the marked pixel (x_px rounds to it, |diff| <= 0.5).
};

/// A matched left-image edgel: the output of the stereo matcher, the input of 3-D geometry.
/// Disparity convention (as Eq. 2.1, always positive for points in front of the rig):
///   disparity_px = (x_left - cx_left) - (x_right - cx_right)
/// where cx are the calibrated image centres; for Middlebury-style rectified pairs with equal
/// centres this is x_left - x_right.
struct MatchedEdgel {
  float x_left_px = 0.0f;
  std::int16_t y_px = 0;
  float disparity_px = 0.0f;
  std::uint32_t contour = 0;  ///< Left contour id (points of one contour are consecutive).
  EdgeSign sign = EdgeSign::positive;
  std::uint8_t scale = 0;  ///< Scale the final disparity comes from (the finest).
  /// True when the disparity was interpolated across a horizontal contour section (thesis
  /// 3.4.1) rather than measured; such points have sign == horizontal.
  bool interpolated = false;
};

}  // namespace marvel::core
