// Multi-scale Laplacian-of-Gaussian zero crossings and their contours (thesis 3.1 steps 1-2, 3.3).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "marvel/core/bounded.hpp"
#include "marvel/core/error.hpp"
#include "marvel/core/image.hpp"
#include "marvel/core/stereo_types.hpp"

namespace marvel::core::stereo {

/// Most filter scales a parameter set may name.
inline constexpr std::size_t kMaxEdgeScales = 4;
/// Largest kernel half-width (taps each side of the centre) of one 1-D filter pass.
inline constexpr int kMaxKernelRadius = 40;
/// Longest linked contour; a longer chain continues as a new contour (points stay ordered).
inline constexpr std::uint32_t kMaxContourLength = 2048;

/// Parameters of the edge stage (thesis 3.1 steps 1-2). Filter widths follow the MPG convention:
/// w is the width of the central negative region of the del^2 G filter, w = 2*sqrt(2)*sigma.
/// The thesis does not list its widths; for its 288x227 images (2.3.2) we use three channels
/// of w = 12, 8, 4 px (sigma 4.24, 2.83, 1.41), coarse to fine, in the spirit of Grimson 1985.
struct EdgeParams {
  /// Filter widths w in pixels, coarse (index 0) to fine; only the first scale_count are used.
  /// Range: (0, 2*sqrt(2)*kMaxKernelRadius/3], strictly decreasing. The Gaussian is cut at
  /// 4 sigma, or at kMaxKernelRadius taps for w > 2*sqrt(2)*kMaxKernelRadius/4 (28.3 px).
  std::array<float, kMaxEdgeScales> filter_width_px{12.0f, 8.0f, 4.0f, 0.0f};
  std::uint32_t scale_count = 3;  ///< 1..kMaxEdgeScales.
  /// A zero crossing is non-trivial when the response slope across it equals that of an ideal
  /// step edge of at least this contrast, in grey levels (0..255). Rejects the crossings that
  /// noise and flat regions produce (thesis 3.1 step 2, "non-trivial zero-crossings").
  float min_contrast = 4.0f;
  /// A crossing whose edge runs within this angle of the image rows is marked horizontal
  /// (thesis 3.3: LH/RH), since matching along rows cannot localise it. Degrees, [0, 90).
  float horizontal_angle_deg = 20.0f;
  /// Interpolate the x position of row crossings linearly in the response (thesis 2.3.3).
  bool subpixel = true;
  /// Sub-pixel vertical resampling before filtering: row y of the filtered image is the input
  /// at row y + vertical_shift_px, interpolated linearly between the two nearest rows (borders
  /// replicated). Pixels, (-1, 1); 0 (the default) filters the image as it is. For the right
  /// image of a rig whose centres differ by dy = cy_right - cy_left rows, the fractional part
  /// dy - round(dy) makes the matcher's whole-row offset round(dy) exact; see
  /// right_image_edge_params.
  float vertical_shift_px = 0.0f;
};

/// The edge parameters for the right image of a rig with vertical centre offset
/// `vertical_offset_px` = cy_right - cy_left (MatchParams::vertical_offset_px): `left` with
/// vertical_shift_px = dy - lround(dy), the part of the offset a whole-row comparison ignores.
[[nodiscard]] EdgeParams right_image_edge_params(const EdgeParams& left,
                                                 float vertical_offset_px) noexcept;

/// Per-pixel zero-crossing map codes (EdgeSign + 1; 0 = no crossing).
enum class ZeroCrossingCode : std::uint8_t { none = 0, positive = 1, negative = 2, horizontal = 3 };

[[nodiscard]] constexpr std::uint8_t code_of(EdgeSign sign) noexcept {
  return static_cast<std::uint8_t>(static_cast<std::uint8_t>(sign) + 1u);
}

/// A linked zero-crossing contour: points [first, first + count) of the scale's point list, in
/// order of arc length along the contour (8-connected steps).
struct EdgeContour {
  std::uint32_t first = 0;
  std::uint32_t count = 0;
  std::uint8_t scale = 0;
};

/// What one run of the edge stage found.
struct EdgeStats {
  std::uint32_t zero_crossings = 0;  ///< Non-trivial crossing pixels marked in the map.
  std::uint32_t positive = 0;
  std::uint32_t negative = 0;
  std::uint32_t horizontal = 0;
  std::uint32_t rejected_weak = 0;     ///< Crossings below min_contrast (trivial).
  std::uint32_t contours = 0;          ///< Contours kept.
  std::uint32_t points = 0;            ///< Points kept.
  std::uint32_t points_dropped = 0;    ///< Points the point buffer had no room for.
  std::uint32_t contours_dropped = 0;  ///< Contours the contour buffer had no room for.
};

/// Caller-owned planes the edge stage works in, all at least the image size (packed or strided).
/// After a run `smooth_x` holds the image smoothed along the rows, `second_x` the image
/// smoothed in both directions (G * I), `response` the LoG response (the discrete Laplacian
/// of G * I); `visited` holds the linking marks (1 where a code is set), which the contour
/// linking consumes. `row` is scratch for one padded image row, then for the classification's
/// bit planes: at least width + 2*kMaxKernelRadius floats (or height + 2*kMaxKernelRadius,
/// whichever is larger).
struct EdgeScratch {
  ImageF32 smooth_x;
  ImageF32 second_x;
  ImageF32 response;
  ImageU8 visited;
  std::span<float> row;
};

/// The per-pixel output of one scale: `codes` (ZeroCrossingCode per pixel) and `subpixel_dx`
/// (x offset of the row crossing from the pixel centre, in [-0.5, 0.5] px; 0 when none).
struct EdgeMaps {
  ImageU8 codes;
  ImageF32 subpixel_dx;
};

/// Stage 3.1 steps 1-2 for one image at one scale: LoG convolution (separable Gaussian
/// smoothing with 4 sigma support, then the Laplacian by fourth-order second differences
/// along x and y; float, borders replicated), non-trivial zero
/// crossings marked by contrast sign, and (when `points`/`contours` are given) 8-connected
/// contours ordered by arc length. Deterministic: the same input gives the same bytes out
/// (also between the baseline, the AVX2 and the AVX-512F builds of the kernels on x86-64). The
/// response is del^2 G up to discretisation: against del^2 G sampled with 6 sigma support
/// (synthetic 288x227 image, rms, after normalising by the unit-step slope) it differs by 0.07%,
/// 0.17% and 1.6% at w = 12, 8, 4, where the earlier sampled del^2 G cut at 3 sigma differed
/// by 2.5%, 1.5% and 0.3% (test_edges.cpp measures the resulting zero-crossing maps).
class EdgeDetector {
 public:
  constexpr explicit EdgeDetector(const EdgeParams& params) noexcept : params_(params) {}

  /// Checks the parameters: invalid_argument when out of their documented ranges.
  [[nodiscard]] static Result<void> validate(const EdgeParams& params) noexcept;

  /// Runs scale `scale` (0 = coarsest) on `image`. Points get EdgePoint::contour = the index of
  /// their contour in `contours` (counting from contours.size() at entry). Errors:
  /// invalid_argument (bad params or scale), capacity_exceeded (a scratch plane, map or the row
  /// buffer smaller than the image). Empty images give an empty result.
  [[nodiscard]] Result<EdgeStats> run(ConstImageU8 image, std::uint32_t scale,
                                      const EdgeScratch& scratch, const EdgeMaps& maps,
                                      Bounded<EdgePoint>* points,
                                      Bounded<EdgeContour>* contours) const noexcept;

  [[nodiscard]] constexpr const EdgeParams& params() const noexcept { return params_; }

 private:
  EdgeParams params_;
};

}  // namespace marvel::core::stereo
