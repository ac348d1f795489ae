// Storage of the features stages for one capacity profile (to live in the board's static arena).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "marvel/core/bounded.hpp"
#include "marvel/core/capacity.hpp"
#include "marvel/core/eigen.hpp"
#include "marvel/core/features/floor_grid.hpp"
#include "marvel/core/features/line_fit.hpp"
#include "marvel/core/features/vertical_edges.hpp"
#include "marvel/core/features/view_assembly.hpp"

namespace marvel::core::features {

/// All storage the geometry / vertical-edge / view-assembly / floor-grid stages need for profile
/// P: scratch plus the per-view and per-data-set edge lists and the data set itself. The owner
/// (CoreArena, a tool, a test) keeps one instance with static storage duration; the stages get
/// spans into it and never allocate.
template <const CapacityProfile& P>
struct FeaturesWorkspace {
  /// Longest contour processed in one piece: twice the image perimeter (longer ones are cut and
  /// the cut is counted).
  static constexpr std::size_t kMaxContourPoints =
      4 * static_cast<std::size_t>(P.max_image_width + P.max_image_height);
  /// Straight segments per contour.
  static constexpr std::size_t kMaxSegmentsPerContour = 128;
  /// Significant vertical edges per left image seen by the interval matcher.
  static constexpr std::size_t kMaxImageEdges = 256;
  /// Candidate pairings of the interval matcher (O(candidates^2) work).
  static constexpr std::size_t kMaxIntervalCandidates = 4096;
  /// Floor-grid contributions: up to kMaxSpreadSamples per vertical edge of the data set.
  static constexpr std::size_t kMaxGridCells =
      static_cast<std::size_t>(P.max_vertical_edges) * kMaxSpreadSamples;

  static_assert(kMaxImageEdges <= 0xFFFF, "interval candidates index edges with 16 bits");
  static_assert(P.max_vertical_edges > 0 && P.max_data_points > 0 && P.max_views > 0);

  std::array<Eigen::Vector3d, kMaxContourPoints> contour_points{};
  std::array<Segment, kMaxSegmentsPerContour> segments{};
  /// Per contour point: disparity, sign code and a work copy (VerticalEdgeScratch::values).
  std::array<double, 3 * kMaxContourPoints> contour_values{};
  /// Roughly vertical pieces of one view (or one left image) awaiting grouping.
  static constexpr std::size_t kMaxFragments = 1024;
  std::array<EdgeFragment, kMaxFragments> fragments{};
  /// Vertical edges of the current view (its own frame) and of the previous view (for the
  /// interval matcher's image edges).
  FixedVector<VerticalEdge, P.max_vertical_edges> view_edges;
  FixedVector<ImageEdge, kMaxImageEdges> previous_image_edges;
  FixedVector<ImageEdge, kMaxImageEdges> current_image_edges;
  std::array<SignedBearing, kMaxImageEdges> previous_bearings{};
  std::array<SignedBearing, kMaxImageEdges> current_bearings{};
  std::array<IntervalCandidate, kMaxIntervalCandidates> candidates{};
  /// Robot turning in place (2.3.5): the first view's image edges (for the step from the last
  /// view back to the first), and the zero-crossing profiles of the first, previous and current
  /// left images (the profile match when too few edges agree; about 96 KB each).
  FixedVector<ImageEdge, kMaxImageEdges> first_image_edges;
  ViewProfile first_profile{};
  ViewProfile previous_profile{};
  ViewProfile current_profile{};
  /// Robot turning, steps with a bare view (BareViewParams): the weak pass' crossings of one
  /// scale at a time, and for three views (the first, previous and current one) a copy of the
  /// left image and its weak-crossing profile (built only when a step needs it).
  FixedVector<EdgePoint, P.max_edge_points> weak_points;
  FixedVector<stereo::EdgeContour, P.max_contours> weak_contours;
  static constexpr std::size_t kImagePixels =
      static_cast<std::size_t>(P.max_image_width) * static_cast<std::size_t>(P.max_image_height);
  std::array<std::array<std::uint8_t, kImagePixels>, 3> turn_left_images{};
  std::array<ViewProfile, 3> weak_profiles{};
  /// Per view of one data set: the heading the caller gave (turntable position or odometry)
  /// and the rotation from the previous view (the last one: from the last view to the first).
  FixedVector<double, P.max_views> view_headings;
  FixedVector<ViewRotation, P.max_views> view_rotations;
  /// Vertical edges of all views of one data set, in the first view's frame.
  FixedVector<VerticalEdge, P.max_vertical_edges> data_set_edges;
  std::array<GridCell, kMaxGridCells> grid_cells{};
  /// The floor data set (Ch. 4), what recognition (Ch. 5) consumes.
  FixedVector<DataPoint, P.max_data_points> data_set;

  [[nodiscard]] VerticalEdgeScratch vertical_edge_scratch() noexcept {
    return {contour_points, segments, contour_values, fragments};
  }
  [[nodiscard]] IntervalMatchScratch interval_match_scratch() noexcept {
    return {previous_bearings, current_bearings, candidates};
  }
};

}  // namespace marvel::core::features
