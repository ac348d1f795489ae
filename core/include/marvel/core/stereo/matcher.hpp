// The disparity-space stereo matcher of one rectified pair (thesis 3.1 modified, 3.2-3.5).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "marvel/core/bounded.hpp"
#include "marvel/core/capacity.hpp"
#include "marvel/core/error.hpp"
#include "marvel/core/image.hpp"
#include "marvel/core/stereo/disparity_space.hpp"
#include "marvel/core/stereo/edges.hpp"
#include "marvel/core/stereo_types.hpp"

namespace marvel::core::stereo {

/// Side of the square cells (pixels) in which a channel's matches are summarised for the next
/// finer channel (steps 6 and 8 look at the 3x3 cells around a point, about 2w of the coarse w).
inline constexpr int kCoarseCellPx = 8;

/// Free parameters of the matching stage (thesis 3.1 steps 3-8, 3.3-3.5). Disparities use the
/// MatchedEdgel convention: d = (x_left - cx_left) - (x_right - cx_right), pixels.
struct MatchParams {
  /// Disparity search range (3.1 step 3: "range of alignments"), pixels, inclusive. The
  /// plane has at most kMaxDisparities columns. The default covers the thesis rig (4 in
  /// baseline, 8.5 mm lens, 0.0276 mm pixels, 2.3.2) from infinity to about 0.5 m.
  float min_disparity_px = 0.0f;
  float max_disparity_px = 64.0f;
  /// epsilon (3.1 step 4.a): right rows y + dy - epsilon .. y + dy + epsilon are searched, to
  /// absorb a slight vertical misalignment. Pixels, 0..kMaxVerticalTolerance.
  std::int32_t vertical_tolerance_px = 1;
  /// dy: cy_right - cy_left, the difference of the calibrated image centres, pixels. Left row
  /// y is compared with right row y + round(dy). (Simulated thesis rig: 111.585 - 112.75.)
  float vertical_offset_px = 0.0f;
  /// cx_right - cx_left, pixels; enters the reported disparity (simulated thesis rig:
  /// 152.915 - 158.415 = -5.5). 0 for Middlebury.
  float centre_offset_x_px = 0.0f;
  /// c, h, g, line tolerance, xi, 3.5.2 epsilon (see PlaneParams). Its figural continuity
  /// length is the lower bound of f; see figural_continuity_fraction.
  PlaneParams plane{};
  /// f as a fraction of the channel's filter width w (3.4.2 footnote): f = max(
  /// plane.figural_continuity_length, ceil(figural_continuity_fraction * w)).
  float figural_continuity_fraction = 0.75f;
  /// Steps 6 and 8: resolve remaining ambiguities and reject matches with the next coarser
  /// channel's matches. When false every channel stands alone and only the finest is output.
  bool coarse_to_fine = true;
  /// Step 8 tolerance as a fraction of the coarser channel's w: a match is inconsistent when it
  /// lies farther than this outside the range of the coarser matches around it (and step 6
  /// only picks a candidate this close to their mean). Not given by the thesis; 0.05 (0.4 px
  /// for w = 8, 0.6 px for w = 12) was chosen on the simulated rooms and Middlebury.
  float coarse_consistency_fraction = 0.05f;
  /// Coarser channels control the search of finer ones (as in Grimson 1985, where the coarse
  /// disparities set the vergence of the finer channels): with coarse_to_fine, a point of a
  /// finer channel with coarser matches around it gets plane columns only within the range
  /// those matches span, widened by the step-8 tolerance and one column on each side (a
  /// match outside it would be rejected by step 8 anyway). Points without coarser support
  /// search the whole range. False: every plane spans the whole range.
  bool coarse_search_window = true;
  /// Uniqueness (Marr and Poggio's constraint, not a step of the thesis): after steps 6 and 8,
  /// a right crossing (on the epipolar row) claimed by two or more left points of the channel
  /// is a match of none of them; it removes most matches of half-occluded left edges.
  bool unique_right_matches = true;
  /// Step 8 against the nearest coarser match: a match is consistent when one of the coarser
  /// channel's matches in the 3x3 cells around it lies within the step-8 tolerance of it (its
  /// clusters, see CoarseCell). False: within the tolerance of the range those matches span,
  /// which lets through matches between the two sides of a depth discontinuity.
  bool coarse_nearest_consistency = true;
  /// Step 8 on the output channel without coarser support: with coarse_to_fine, a match of the
  /// finest channel with no coarser match in the 3x3 cells around it (nothing to be consistent
  /// with) is rejected as step 8's are. Coarser channels keep such matches (they set the search
  /// of the next channel). False: a match without coarser matches around it passes step 8.
  bool require_coarse_support = true;
  /// Figural continuity (5-2.b) rechecked on the channel's matches after steps 6 and 8 and the
  /// uniqueness check, as 5-2.c rechecks it after removing segments: runs of a contour's
  /// matched points with fewer than f measured points are unmatched, and so are horizontal
  /// points whose interpolation (5-2.a) lost the measured match at one end.
  bool final_figural_recheck = true;
  /// Disparity updating along the matched contour (after the recheck): a measured match takes
  /// the mean of the measured matches of its contour within this many points of it whose
  /// disparities lie within plane.consistent_disparity_tolerance_px of its own; on a straight
  /// piece of the disparity-space contour (5-2.c) that is the line's value at the point, with
  /// the positional noise of single crossings averaged out. 0 keeps every crossing's own value.
  /// 0..64.
  std::uint32_t disparity_smoothing_points = 3;
  /// Contrast compatibility (after step 8, on the output channel): the intensity steps across a
  /// match's left and right crossings, |I(x + sigma) - I(x - sigma)| on the images with the
  /// channel's sigma = w / (2 sqrt 2), must be in a ratio (min + 1) / (max + 1) of at least
  /// this. One edge seen by both cameras has about the same step; a smaller ratio pairs two
  /// different edges (a strong step in one image with a weak crossing of texture or noise in the
  /// other). A rejected match is treated as step 8's are (the final figural recheck). Not a step
  /// of the thesis, which matches by contrast sign only. 0 turns it off; 0..1.
  float min_contrast_ratio = 0.15f;
};

/// Counters of one channel (filter scale).
struct ScaleMatchStats {
  EdgeStats left_edges;
  EdgeStats right_edges;
  std::uint32_t right_dropped = 0;  ///< Right crossings the +-epsilon band lists had no room for.
  PlaneStats plane;                 ///< Summed over the left contours' planes.
  /// Left contour points with exactly one surviving match after each stage (Figs. 3-11..3-16),
  /// then the channel's output after steps 6 and 8.
  std::uint32_t after_matching = 0;
  std::uint32_t after_extension = 0;
  std::uint32_t after_figural = 0;
  std::uint32_t after_gradient = 0;
  std::uint32_t after_subsumption = 0;
  std::uint32_t after_consistency = 0;
  std::uint32_t output = 0;
  std::uint32_t coarse_resolved = 0;  ///< Ambiguous points resolved by the coarser channel (6).
  std::uint32_t coarse_rejected = 0;  ///< Matches inconsistent with the coarser channel (8).
  /// Output-channel matches without a coarser match around them
  /// (MatchParams::require_coarse_support).
  std::uint32_t coarse_unsupported = 0;
  std::uint32_t not_unique = 0;  ///< Matches sharing their right crossing (uniqueness).
  /// Matches whose two crossings' intensity steps differ too much
  /// (MatchParams::min_contrast_ratio).
  std::uint32_t contrast_rejected = 0;
  /// Matches unmatched by the final figural recheck (MatchParams::final_figural_recheck).
  std::uint32_t removed_recheck = 0;
  /// Contours with fewer than f non-horizontal points: no plane is built for them (they cannot
  /// pass 5-2.b); their points carry no stage marks.
  std::uint32_t skipped_contours = 0;
  std::uint32_t figural_continuity_length = 0;  ///< f used for this channel.
};

/// What one pair produced.
struct MatchStats {
  std::uint32_t scales = 0;
  std::array<ScaleMatchStats, kMaxEdgeScales> scale{};
  std::uint32_t matched = 0;         ///< Edgels appended to the output.
  std::uint32_t output_dropped = 0;  ///< Edgels the output had no room for.
};

/// Disparity clusters kept per kCoarseCellPx cell for step 8
/// (MatchParams::coarse_nearest_consistency).
inline constexpr std::uint32_t kCoarseClusters = 4;

/// One channel's matches in one kCoarseCellPx square, for steps 6 and 8: their range, sum and
/// count, and up to kCoarseClusters disjoint disparity intervals that hold them all (a match
/// within the next channel's step-8 tolerance of an interval joins it; when all are in use
/// the nearest interval is widened).
struct CoarseCell {
  float min_disparity = 0.0f;
  float max_disparity = 0.0f;
  float sum_disparity = 0.0f;
  std::uint32_t count = 0;
  std::array<float, kCoarseClusters> cluster_min{};
  std::array<float, kCoarseClusters> cluster_max{};
  std::uint32_t clusters = 0;
};

/// The matches of the 3x3 cells around a cell: range, sum and count (steps 6, 8, search window).
struct CoarseSummary {
  float min_disparity = 0.0f;
  float max_disparity = 0.0f;
  float sum_disparity = 0.0f;
  std::uint32_t count = 0;
};

/// Largest epsilon (MatchParams::vertical_tolerance_px).
inline constexpr int kMaxVerticalTolerance = 8;

/// Disparity marker of a contour point without a match (point_disparities).
inline constexpr float kNoDisparity = -1.0e30f;

/// Non-owning view of a workspace (see StereoWorkspace); all spans at the workspace capacity.
struct StereoWorkspaceView {
  EdgeScratch edge;
  EdgeMaps left_maps;
  EdgeMaps right_maps;
  std::uint32_t scales = 0;  ///< Channels the workspace has room for.
  std::array<std::span<EdgePoint>, kMaxEdgeScales> points{};
  std::array<std::span<EdgeContour>, kMaxEdgeScales> contours{};
  std::array<std::span<std::uint8_t>, kMaxEdgeScales> marks{};
  std::array<std::span<float>, kMaxEdgeScales> disparities{};
  std::span<std::uint32_t> point_counts;    ///< One per channel, written by the matcher.
  std::span<std::uint32_t> contour_counts;  ///< One per channel, written by the matcher.
  std::span<PlaneEntry> plane_cells;        ///< kMaxPlaneEntries: one sparse plane.
  std::span<std::uint32_t> plane_offsets;   ///< kMaxContourLength + 1.
  std::span<std::uint8_t> horizontal;       ///< kMaxContourLength.
  /// The right image's positive and negative zero crossings of the current channel as bit maps
  /// (RP and RN of 3.3): bit x of row y, sign s (0 positive, 1 negative) is bit x % 64 of word
  /// (2y + s) * ceil(width / 64) + x / 64.
  std::span<std::uint64_t> right_bits;
  /// Per right row r = -kMaxVerticalTolerance .. height - 1 + kMaxVerticalTolerance and sign,
  /// the OR of the crossing bit maps of the rows within +-epsilon of r other than r itself (the
  /// band's off-epipolar rows): bit x of word (2 (r + kMaxVerticalTolerance) + s) *
  /// ceil(width / 64) + x / 64.
  std::span<std::uint64_t> near_bits;
  std::span<PlaneRow> rows;  ///< kMaxContourLength.
  PlaneScratch* plane_scratch = nullptr;
  std::span<CoarseCell> coarse_a;
  std::span<CoarseCell> coarse_b;
  std::span<CoarseSummary> coarse_around;  ///< The coarser channel's 3x3-cell summaries.
};

/// All storage of the stereo stage for capacity profile P (thesis 3.1-3.5): filter planes,
/// zero-crossing maps of both images, the left contours of every channel with their stage
/// marks and disparities (kept after a run for drawing Figs. 3-10..3-16), the right image's
/// crossings by row, one sparse disparity-space plane and its scratch, and the coarse-to-fine
/// summaries. Put one in the static arena.
template <const CapacityProfile& P>
struct StereoWorkspace {
  static constexpr int kWidth = P.max_image_width;
  static constexpr int kHeight = P.max_image_height;
  static constexpr std::size_t kScales = P.edge_scales;
  static constexpr std::size_t kCoarseCells =
      static_cast<std::size_t>((kWidth + kCoarseCellPx - 1) / kCoarseCellPx) *
      static_cast<std::size_t>((kHeight + kCoarseCellPx - 1) / kCoarseCellPx);
  static_assert(kScales >= 1 && kScales <= kMaxEdgeScales, "profile edge_scales out of range");
  static_assert(P.max_edge_points <= (1u << 24),
                "the uniqueness check keeps point indices in a float plane (exact below 2^24)");

  ImageBuffer<float, kWidth, kHeight> smooth_x;
  ImageBuffer<float, kWidth, kHeight> second_x;
  ImageBuffer<float, kWidth, kHeight> response;
  ImageBuffer<float, kWidth, kHeight> left_subpixel;
  ImageBuffer<float, kWidth, kHeight> right_subpixel;
  ImageBuffer<std::uint8_t, kWidth, kHeight> visited;
  ImageBuffer<std::uint8_t, kWidth, kHeight> left_codes;
  ImageBuffer<std::uint8_t, kWidth, kHeight> right_codes;
  std::array<float, static_cast<std::size_t>(std::max(kWidth, kHeight) + 2 * kMaxKernelRadius)>
      row{};
  std::array<std::array<EdgePoint, P.max_edge_points>, kScales> points{};
  std::array<std::array<EdgeContour, P.max_contours>, kScales> contours{};
  std::array<std::array<std::uint8_t, P.max_edge_points>, kScales> marks{};
  std::array<std::array<float, P.max_edge_points>, kScales> disparities{};
  std::array<std::uint32_t, kScales> point_counts{};
  std::array<std::uint32_t, kScales> contour_counts{};
  std::array<PlaneEntry, kMaxPlaneEntries> plane_cells{};
  std::array<std::uint32_t, kMaxContourLength + 1> plane_offsets{};
  std::array<std::uint8_t, kMaxContourLength> horizontal{};
  std::array<std::uint64_t, static_cast<std::size_t>(2 * kHeight * ((kWidth + 63) / 64))>
      right_bits{};
  std::array<std::uint64_t, static_cast<std::size_t>(2 * (kHeight + 2 * kMaxVerticalTolerance) *
                                                     ((kWidth + 63) / 64))>
      near_bits{};
  std::array<PlaneRow, kMaxContourLength> rows{};
  PlaneScratch plane_scratch{};
  std::array<CoarseCell, kCoarseCells> coarse_a{};
  std::array<CoarseCell, kCoarseCells> coarse_b{};
  std::array<CoarseSummary, kCoarseCells> coarse_around{};

  [[nodiscard]] StereoWorkspaceView view() noexcept {
    StereoWorkspaceView v;
    v.edge = EdgeScratch{*smooth_x.view(kWidth, kHeight), *second_x.view(kWidth, kHeight),
                         *response.view(kWidth, kHeight), *visited.view(kWidth, kHeight),
                         std::span<float>(row)};
    v.left_maps = EdgeMaps{*left_codes.view(kWidth, kHeight), *left_subpixel.view(kWidth, kHeight)};
    v.right_maps =
        EdgeMaps{*right_codes.view(kWidth, kHeight), *right_subpixel.view(kWidth, kHeight)};
    v.scales = static_cast<std::uint32_t>(kScales);
    for (std::size_t s = 0; s < kScales; ++s) {
      v.points[s] = points[s];
      v.contours[s] = contours[s];
      v.marks[s] = marks[s];
      v.disparities[s] = disparities[s];
    }
    v.point_counts = point_counts;
    v.contour_counts = contour_counts;
    v.plane_cells = plane_cells;
    v.plane_offsets = plane_offsets;
    v.horizontal = horizontal;
    v.right_bits = right_bits;
    v.near_bits = near_bits;
    v.rows = rows;
    v.plane_scratch = &plane_scratch;
    v.coarse_a = coarse_a;
    v.coarse_b = coarse_b;
    v.coarse_around = coarse_around;
    return v;
  }

  /// After a run: the left contour points of channel `scale` (0 = coarsest), their stage_mark
  /// bits and their channel disparities (kNoDisparity when unmatched), index-aligned.
  [[nodiscard]] std::span<const EdgePoint> left_points(std::size_t scale) const noexcept {
    return std::span<const EdgePoint>(points[scale]).first(point_counts[scale]);
  }
  [[nodiscard]] std::span<const EdgeContour> left_contours(std::size_t scale) const noexcept {
    return std::span<const EdgeContour>(contours[scale]).first(contour_counts[scale]);
  }
  [[nodiscard]] std::span<const std::uint8_t> stage_marks(std::size_t scale) const noexcept {
    return std::span<const std::uint8_t>(marks[scale]).first(point_counts[scale]);
  }
  [[nodiscard]] std::span<const float> point_disparities(std::size_t scale) const noexcept {
    return std::span<const float>(disparities[scale]).first(point_counts[scale]);
  }
};

/// The matcher (thesis 3.1 with the modified steps 4-5): for each channel, coarse to fine,
/// edges of both images (steps 1-2), the disparity-space plane of every left contour at every
/// disparity with the +-epsilon vertical tolerance (steps 3-5), following, validity checks and
/// disambiguation in the plane (5-1..5-3), then coarser-channel disambiguation (6) and
/// consistency (8). The finest channel's matches are the output. The planes are sparse: a
/// point's row lists the right crossings of its sign on rows y + dy +- epsilon inside the
/// disparity range, taken from the right crossings sorted by row, so the work grows with the
/// number of candidate matches, not with the width of the disparity range.
class StereoMatcher {
 public:
  constexpr StereoMatcher(const EdgeParams& edges, const MatchParams& match) noexcept
      : edges_(edges), match_(match) {}

  /// invalid_argument when a parameter is out of its documented range (including a disparity
  /// range wider than kMaxDisparities columns).
  [[nodiscard]] static Result<void> validate(const EdgeParams& edges,
                                             const MatchParams& match) noexcept;

  /// Matches one rectified pair and APPENDS the finest channel's matched left edgels to `out`
  /// (points of one left contour consecutive, contours in raster order of their first-found
  /// pixel; interpolated = a horizontal point, its disparity from 3.4.1 extension). Errors:
  /// size_mismatch (left/right sizes differ), capacity_exceeded (image larger than the workspace,
  /// or more channels than it holds), invalid_argument (parameters). Empty, blank or saturated
  /// images give an empty valid result.
  [[nodiscard]] Result<MatchStats> run(ConstImageU8 left, ConstImageU8 right,
                                       const StereoWorkspaceView& ws,
                                       Bounded<MatchedEdgel>& out) const noexcept;

  template <const CapacityProfile& P>
  [[nodiscard]] Result<MatchStats> run(ConstImageU8 left, ConstImageU8 right,
                                       StereoWorkspace<P>& ws,
                                       Bounded<MatchedEdgel>& out) const noexcept {
    return run(left, right, ws.view(), out);
  }

  [[nodiscard]] constexpr const EdgeParams& edge_params() const noexcept { return edges_; }
  [[nodiscard]] constexpr const MatchParams& match_params() const noexcept { return match_; }

 private:
  EdgeParams edges_;
  MatchParams match_;
};

}  // namespace marvel::core::stereo
