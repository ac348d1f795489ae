// Reliable data (thesis 2.3.4): long, roughly vertical 3-D edges from matched left contours.
#pragma once

#include <cstdint>
#include <span>

#include "marvel/core/bounded.hpp"
#include "marvel/core/eigen.hpp"
#include "marvel/core/error.hpp"
#include "marvel/core/features/geometry.hpp"
#include "marvel/core/features/line_fit.hpp"
#include "marvel/core/rig.hpp"
#include "marvel/core/stereo/edges.hpp"
#include "marvel/core/stereo_types.hpp"

namespace marvel::core::features {

/// One significant vertical edge: a 3-D straight line segment, robot frame, millimetres. As
/// produced by extract_vertical_edges it is in the frame of its own view; after
/// add_view_to_data_set (view_assembly.hpp) in the frame of the data set's first view.
struct VerticalEdge {
  RobotPoint bottom;    ///< End with the lower z.
  RobotPoint top;       ///< End with the higher z.
  RobotPoint midpoint;  ///< (bottom + top) / 2: the point projected to the floor (4.2).
  /// Discretisation bounds of the midpoint (2.3.3), axis-aligned in the edge's current frame
  /// (after a rotation: the axis-aligned box around the rotated bounds).
  PointBounds uncertainty;
  double midpoint_disparity_px = 0.0;  ///< Disparity at which the midpoint is seen (> 0).
  double left_column_px = 0.0;         ///< Column of the midpoint in its own view's left image.
  double length_mm = 0.0;
  double tilt_deg = 0.0;               ///< Angle between the edge and the vertical, [0, 90].
  std::uint32_t support = 0;           ///< Matched edgels on the fitted segment.
  std::uint32_t contour = 0;           ///< Left contour id (MatchedEdgel::contour) it came from.
  std::uint16_t view = 0;              ///< Index of the view it was seen in (set by assembly).
  EdgeSign sign = EdgeSign::positive;  ///< Contrast sign: the contour's first non-horizontal one.
};

/// Parameters of the vertical-edge stage (thesis 2.3.4; values not in the thesis are marked).
struct VerticalEdgeParams {
  /// Edges must be within this angle of vertical (2.3.4: 25 deg).
  double max_tilt_deg = 25.0;
  /// Edges must be longer than this (2.3.4: 2 ft). For a grouped edge the length tested is
  /// the part its pieces cover (the gaps between them are not evidence).
  double min_length_mm = 2.0 * kMmPerFoot;
  /// Edges whose midpoint lies below this height are reflections in the floor (2.3.4: negative
  /// z is eliminated).
  double floor_height_mm = 0.0;
  /// Edges whose midpoint is at or above this height are ceiling features (2.3.4; the thesis
  /// gives no value: 8 ft, i.e. the top foot of a 9 ft office ceiling).
  double ceiling_height_mm = 8.0 * kMmPerFoot;
  /// Split-and-merge tolerance, in disparity space (alpha, gamma, disparity), pixels. Straight
  /// 3-D lines are straight there (the map is projective) and the measurement noise is about
  /// isotropic (+-0.5 px positions, +-1 px disparity), so one pixel tolerance fits all depths.
  /// Not in the thesis.
  double line_tolerance_px = 1.5;
  /// Edges (after grouping) with fewer edgels are ignored (not in the thesis).
  std::uint32_t min_support = 8;
  /// Straight pieces with fewer edgels are ignored before grouping (not in the thesis);
  /// without grouping min_support applies to every piece.
  std::uint32_t min_fragment_support = 4;
  /// Group collinear straight pieces of different contours into one edge before the length
  /// test: the edge stage cuts a long vertical into several contours at every junction (a
  /// bookcase side at each shelf, a window frame at each mullion), which alone would be shorter
  /// than 2 ft. Pieces are grouped when they have the same sign, leave a row gap of at most
  /// group_max_gap_px (overlap at most group_max_overlap_px), and the shorter one's end points
  /// lie within group_tolerance_px (column) and group_disparity_tolerance_px of the longer
  /// one's disparity-space line. Not in the thesis.
  bool group_collinear = true;
  double group_max_gap_px = 40.0;
  double group_max_overlap_px = 3.0;
  double group_tolerance_px = 2.5;
  double group_disparity_tolerance_px = 2.0;
  /// Sign of each straight piece: true (the default) gives each piece the majority sign of its
  /// own non-horizontal edgels (ties: the contour's first non-horizontal sign); false gives
  /// every piece of a contour the contour's first sign. A zero-crossing contour can turn a
  /// corner and come back along an edge of the other contrast (the two sides of a window bar
  /// joined along a cross bar), so with the contour's sign such a piece carries the wrong sign
  /// and cannot group with the collinear pieces of its own side: a bug of the grouping, which
  /// is why it is on. On the turntable views it keeps 432 edges instead of 343 (depth within
  /// bounds 98.8 % instead of 98.3 %), and the simulated tour's windows give the same mullions
  /// in every visit (docs/pipeline-accuracy.md, docs/eval-protocol.md). Not in the thesis.
  bool sign_per_piece = true;
  /// Pieces leaning more than this from the image columns (on the sensor) are not vertical
  /// candidates at all; the 3-D tilt test (max_tilt_deg) is made after grouping, since the
  /// disparity noise of a short piece makes its own 3-D tilt meaningless. Not in the thesis.
  double max_image_tilt_deg = 35.0;
  /// Disparities at or below this are not usable (the edgel is ignored and counted).
  double min_disparity_px = 0.05;
  GeometryParams geometry;  ///< For the midpoint's uncertainty.
};

/// What the stage did. Every edgel, segment and edge is accounted for in one counter.
struct VerticalEdgeStats {
  std::uint32_t contours = 0;             ///< Runs of consecutive edgels with one contour id.
  std::uint32_t segments = 0;             ///< Straight segments found by split-and-merge.
  std::uint32_t edges = 0;                ///< Vertical edges offered to the output.
  std::uint32_t edgels_invalid = 0;       ///< Non-finite position/disparity or disparity too small.
  std::uint32_t edgels_dropped = 0;       ///< Beyond the workspace's contour capacity.
  std::uint32_t segments_refused = 0;     ///< Splits not made: segment workspace full.
  std::uint32_t rejected_few_edgels = 0;  ///< Segments (or contours) below min_support.
  std::uint32_t rejected_tilt = 0;        ///< More than max_tilt_deg from vertical.
  std::uint32_t rejected_short = 0;       ///< Not longer than min_length_mm.
  std::uint32_t rejected_below_floor = 0;  ///< Reflections.
  std::uint32_t rejected_ceiling = 0;      ///< Ceiling features.
  std::uint32_t rejected_geometry = 0;     ///< Fit failed or an end point had no usable depth.
  std::uint32_t grouped = 0;            ///< Pieces joined to a collinear piece of another contour.
  std::uint32_t fragments_dropped = 0;  ///< Pieces judged alone: the fragment scratch was full.
};

/// Scratch entry of the vertical-edge stage: a straight, roughly vertical piece waiting to be
/// grouped; end points in disparity space (alpha right, gamma up, disparity), pixels.
struct EdgeFragment {
  Eigen::Vector3d low = Eigen::Vector3d::Zero();   ///< End with the lower gamma.
  Eigen::Vector3d high = Eigen::Vector3d::Zero();  ///< End with the higher gamma.
  std::uint32_t support = 0;
  std::uint32_t contour = 0;
  double covered_px = 0.0;  ///< Rows (gamma) covered by its pieces, gaps excluded.
  /// Image edges: the pieces' stereo disparity (support-weighted mean of the pieces that have
  /// one) and the support it rests on (0: none).
  double disparity_px = 0.0;
  double disparity_support = 0.0;
  EdgeSign sign = EdgeSign::positive;
  bool alive = true;
};

/// Caller-owned scratch of the vertical-edge and image-edge stages: one contour's points, its
/// segments and per-point values. Sized by the workspace (workspace.hpp); the stages never keep
/// pointers into it after returning.
struct VerticalEdgeScratch {
  std::span<Eigen::Vector3d> contour_points;  ///< Longer contours are cut (edgels_dropped).
  std::span<Segment> segments;                ///< Per contour.
  /// Image edges: 3 x contour_points.size() (per point disparity, sign, and a work copy for
  /// medians); fewer cut the contours to a third of this size. Vertical edges: when it holds
  /// kAxisValues x segments.size(), split-and-merge's fitted axes of one contour's segments, so
  /// the pieces are not fitted again (same output either way).
  std::span<double> values;
  /// Vertical edges: the pieces of one view awaiting grouping (O(n^2) work); pieces beyond it
  /// are judged alone and counted. Empty: no grouping.
  std::span<EdgeFragment> fragments;
};

/// For each run of consecutive edgels with the same contour id (in contour order, as the matcher
/// emits them), fits straight 3-D segments by split-and-merge (in disparity space); keeps the
/// pieces leaning at most max_image_tilt_deg in the image, groups collinear pieces of different
/// contours (group_collinear, with scratch.fragments), and appends each piece or group that is
/// within max_tilt_deg of vertical, longer than min_length_mm (the rows its pieces cover), not
/// below the floor and not at the ceiling to `out` (which is not cleared; overflow is counted
/// by `out`). Output order: pieces judged alone (no grouping, or the fragment scratch full) as
/// they come, then the groups in the order of their first piece (contour order, then along the
/// contour). Deterministic. Errors: invalid_argument for an unusable rig, parameters or an empty
/// scratch.
[[nodiscard]] Result<VerticalEdgeStats> extract_vertical_edges(std::span<const MatchedEdgel> edgels,
                                                               const StereoRig& rig,
                                                               const VerticalEdgeParams& params,
                                                               VerticalEdgeScratch scratch,
                                                               Bounded<VerticalEdge>& out) noexcept;

/// A significant vertical edge of one left image (2.3.5), as the interval matcher sees it.
struct ImageEdge {
  /// Column where the edge's image line crosses the left image's horizon row cy_left
  /// (extrapolated). That point is the image of the 3-D line's point at camera height, so a
  /// rotation about the left focal point shifts its bearing exactly, for any straight edge.
  double column_px = 0.0;
  EdgeSign sign = EdgeSign::positive;
  double length_px = 0.0;  ///< Image length of the piece (0: unknown).
  /// Median stereo disparity of the piece's matched points (0: not matched / unknown).
  double disparity_px = 0.0;
};

/// Parameters of the left-image edge stage (2.3.5; the thesis gives no values).
struct ImageEdgeParams {
  /// Pieces must lean at most this far from the image columns (on the sensor, so pixel aspect
  /// is taken into account). A vertical 3-D edge is a vertical image line (level cameras).
  double max_tilt_deg = 15.0;
  /// Pieces must be at least this long in the image, pixels.
  double min_length_px = 20.0;
  /// Split-and-merge tolerance of the contour trace, pixels.
  double line_tolerance_px = 1.0;
  /// A piece has a disparity when at least this share of its points are matched.
  double min_matched_fraction = 0.3;
  /// Group collinear pieces of different contours (same sign, a row gap of at most
  /// group_max_gap_px, the shorter one's ends within group_tolerance_px of the longer one's
  /// line) before the length test, as for the 3-D vertical edges; pieces of at least
  /// min_piece_length_px take part, and a group's length is the rows its pieces cover.
  bool group_collinear = true;
  double min_piece_length_px = 10.0;
  double group_max_gap_px = 20.0;
  double group_tolerance_px = 1.0;
};

/// What the image-edge stage did.
struct ImageEdgeStats {
  std::uint32_t contours = 0;
  std::uint32_t segments = 0;
  std::uint32_t edges = 0;              ///< Offered to the output.
  std::uint32_t with_disparity = 0;     ///< Of those, with a stereo disparity.
  std::uint32_t rejected_tilt = 0;      ///< Straight pieces leaning more than max_tilt_deg.
  std::uint32_t rejected_short = 0;     ///< Shorter than min_length_px (or whole contours
                                        ///< spanning too few rows for any such piece).
  std::uint32_t points_invalid = 0;     ///< Non-finite points, or contours out of range.
  std::uint32_t points_dropped = 0;     ///< Beyond the scratch's contour capacity.
  std::uint32_t segments_refused = 0;   ///< Splits not made: segment scratch full.
  std::uint32_t grouped = 0;            ///< Pieces joined to a collinear piece.
  std::uint32_t fragments_dropped = 0;  ///< Pieces judged alone: the fragment scratch was full.
};

/// The significant vertical edges of a left image from its zero-crossing contours (one filter
/// scale of the edge stage, stereo/edges.hpp): the straight pieces of each contour (split and
/// merge of the point chain) that are near vertical and long, each with its sign (the majority
/// of its non-horizontal points) and, when `disparities` is not empty (index-aligned with
/// `points`; values <= 0 or non-finite mean unmatched), the median disparity of its matched
/// points. Appends to `out` (not cleared; overflow counted by `out`) in contour order.
/// Deterministic. Errors: invalid_argument for an unusable rig, parameters, an empty scratch or
/// `disparities` of a size other than 0 or points.size().
[[nodiscard]] Result<ImageEdgeStats> extract_image_edges(
    std::span<const EdgePoint> points, std::span<const stereo::EdgeContour> contours,
    std::span<const float> disparities, const StereoRig& rig, const ImageEdgeParams& params,
    VerticalEdgeScratch scratch, Bounded<ImageEdge>& out) noexcept;

namespace detail {
/// The grouping step of both stages, for tests: each live fragment absorbs every later live
/// collinear one of its sign (the rules of VerticalEdgeParams' group_* fields), repeating while
/// it grows; returns the number absorbed. `plain` scans every pair (the reference); otherwise
/// each sign's fragments are grouped apart from an index list (the stages' way, up to 1024
/// fragments; the same absorptions in the same order).
std::uint32_t group_collinear_fragments(std::span<EdgeFragment> fragments, double max_gap_px,
                                        double max_overlap_px, double tolerance_px,
                                        double disparity_tolerance_px, bool plain) noexcept;
}  // namespace detail

}  // namespace marvel::core::features
