// Stereo renderer of a scene state (thesis Section 2.3 rig): left/right 8-bit images plus the
// left image's true disparity and depth, rendered column by column at full sensor resolution
// and averaged down as the thesis' frame grabber did.
#pragma once

#include <cstdint>
#include <expected>
#include <string>
#include <vector>

#include "marvel/core/rig.hpp"
#include "marvel/imageio/image.hpp"
#include "marvel/sim/world/acquisition.hpp"
#include "marvel/sim/world/scene.hpp"

namespace marvel::sim::world {

/// The thesis rig (Section 2.3.2) at the processing resolution 288 x 227: pixels 0.0276 x
/// 0.0268 mm, f = 8.5 mm, baseline 4 in, optical axes 44 5/8 in above the floor, image centres
/// of the board file: left ((317.33-0.5)/2, (226.00-0.5)/2), right ((306.33-0.5)/2,
/// (223.67-0.5)/2). Render it with oversample 2 (the 576 x 454 sensor).
[[nodiscard]] core::StereoRig thesis_rig();
/// A 640 x 480 variant with the thesis' field of view (square 0.0124 mm pixels, centred).
[[nodiscard]] core::StereoRig vga_rig();

struct RenderOptions {
  /// Sensor pixels per processing pixel in each direction (2: the thesis' 2x2 averaging).
  int oversample = 2;
  /// Gaussian optical blur, sigma in sensor pixels (0 = none).
  double blur_sigma_px = 0.6;
  /// Sensor noise, sigma in grey levels per sensor pixel, added before averaging.
  double noise_sigma = 2.0;
  /// Exposure gains of the two cameras (the right camera is slightly darker by default).
  double left_gain = 1.0;
  double right_gain = 0.96;
  /// Extra vertical misalignment of the right camera in processing pixels (a small pitch):
  /// content moves down in the right image by this much. Ground truth is unaffected.
  double right_vertical_offset_px = 0.0;
  /// Mirror images in the floor with the room's floor_reflectance (tile floors, 2.3.4).
  bool floor_reflections = true;
  /// Overall exposure: radiance to grey level scale.
  double exposure = 1.0;
};

/// One rendered stereo view with its ground truth.
/// Conventions: image coordinates x to the right, y down, pixel (i, j) centred on (i, j); the
/// disparity is delta = (x_L - cx_L) - (x_R - cx_R) > 0 in processing pixels, measured from
/// each camera's image centre, so depth_mm = f * b / (w * delta) (Eq. 2.1) and the match of
/// left pixel x_L lies in the right image at column x_R = x_L - delta - cx_L + cx_R and row
/// y_R = y_L - cy_L + cy_R (+ right_vertical_offset_px). The thesis writes delta = beta - alpha
/// with the same magnitude. Depth is the y distance along the optical axis (Eq. 2.1).
/// Ground truth is of the visible surface (floor reflections are not in it). Both are block
/// means over the oversample x oversample sensor pixels of a processing pixel (disparity is
/// averaged, depth follows from it by Eq. 2.1); `mixed` is 255 where the block's disparities
/// spread by more than 0.25 px (occlusion boundaries), else 0; `occluded` is 255 where the
/// left pixel's surface is not what the right camera sees at the match (half-occlusions and
/// matches outside the right image), else 0.
struct RenderedView {
  imageio::Image<std::uint8_t> left;
  imageio::Image<std::uint8_t> right;
  imageio::Image<float> disparity_px;
  imageio::Image<float> depth_mm;
  imageio::Image<std::uint8_t> mixed;
  imageio::Image<std::uint8_t> occluded;
  Pose pose;  ///< The true rig pose in the room frame (left focal point, optical axis heading).
};

enum class RenderErrorKind : std::uint8_t {
  invalid_rig,      ///< Non-positive sizes, focal length, pixel size or baseline.
  invalid_options,  ///< oversample outside 1..8, negative sigma or gains.
  empty_scene,      ///< The state has no floor polygon.
};

struct RenderError {
  RenderErrorKind kind = RenderErrorKind::invalid_rig;
  std::string message;
};

template <class T>
using RenderResult = std::expected<T, RenderError>;

/// Renders the stereo pair seen from `view` (the rig pose in the room frame). Deterministic:
/// the same inputs and seed give the same bytes; the seed drives only the sensor noise.
[[nodiscard]] RenderResult<RenderedView> render_view(const SceneState& state,
                                                     const core::StereoRig& rig,
                                                     const RenderOptions& options, const Pose& view,
                                                     std::uint64_t seed);

/// All views of a data set at the state's visit pose, view k rotated by plan.views[k].true_deg.
/// Each view's noise seed is derived from (seed, k).
[[nodiscard]] RenderResult<std::vector<RenderedView>> render_visit(const SceneState& state,
                                                                   const core::StereoRig& rig,
                                                                   const RenderOptions& options,
                                                                   const AcquisitionPlan& plan,
                                                                   std::uint64_t seed);

}  // namespace marvel::sim::world
