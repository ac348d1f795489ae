// Pavlidis split-and-merge and least-squares 3-D line fits of point chains (thesis 2.3.4).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "marvel/core/bounded.hpp"
#include "marvel/core/eigen.hpp"
#include "marvel/core/error.hpp"

namespace marvel::core::features {

/// A least-squares (orthogonal) straight line through a set of points, in the points' units.
struct Line3 {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  ///< Unit length.
  double max_distance = 0.0;  ///< Largest orthogonal distance of a fitted point from the line.
  double rms_distance = 0.0;
  double t_min = 0.0;  ///< Extent of the points' projections onto the line (from the centroid).
  double t_max = 0.0;

  [[nodiscard]] Eigen::Vector3d at(double t) const noexcept { return centroid + t * direction; }
};

/// Orthogonal least-squares line through `points` (principal axis of their scatter, found by a
/// fixed number of power iterations, deterministic). Errors: empty_input for fewer than two
/// points, numeric_failure for non-finite points or if all points coincide.
[[nodiscard]] Result<Line3> fit_line(std::span<const Eigen::Vector3d> points) noexcept;

/// A run of consecutive points [first, last] (indices into the chain, inclusive). Adjacent
/// segments share their breakpoint: segment k+1 starts where segment k ends.
struct Segment {
  std::uint32_t first = 0;
  std::uint32_t last = 0;
  [[nodiscard]] constexpr std::uint32_t size() const noexcept { return last - first + 1; }
};

/// Parameters of split-and-merge. The tolerance is in the units of the points; the features
/// stage runs it in disparity space (pixels, see vertical_edges.hpp).
struct SplitMergeParams {
  /// A segment is split (and two neighbours are merged) if the largest orthogonal distance of its
  /// points from its least-squares line exceeds (does not exceed) this.
  double tolerance = 1.0;
};

/// What split-and-merge did. `splits_refused` counts splits not made because `out` was full
/// (the segment is kept unsplit; also counted in out.dropped()).
struct SplitMergeStats {
  std::uint32_t splits = 0;
  std::uint32_t merges = 0;
  std::uint32_t splits_refused = 0;
};

/// Pavlidis split-and-merge over the chain `points` (in order): start from one segment, split
/// at the point farthest from the segment's chord while the segment's least-squares fit exceeds
/// the tolerance, then repeatedly merge the adjacent pair whose union fits best, as long as it
/// fits within the tolerance. `out` is cleared and receives the segments in chain order.
/// Bounded: at most out.capacity() segments; O(points x segments) work per step.
/// Errors: empty_input for fewer than two points, invalid_argument for an empty `out` or a
/// tolerance that is not positive and finite, numeric_failure for non-finite points.
[[nodiscard]] Result<SplitMergeStats> split_and_merge(std::span<const Eigen::Vector3d> points,
                                                      const SplitMergeParams& params,
                                                      Bounded<Segment>& out) noexcept;

/// Values per segment of split_and_merge's optional axes: centroid x, y, z, direction x, y, z.
inline constexpr std::size_t kAxisValues = 6;

/// split_and_merge, also giving the least-squares axis of each output segment where it fitted
/// one: when axis_values.size() >= kAxisValues * out.capacity(), axis_values[kAxisValues * k ..]
/// receive out[k]'s centroid and direction exactly as fit_line finds them (the same
/// computation), or NaN first when split-and-merge did not fit that segment (short, merged or
/// unsplittable segments); a smaller span is not used. Segments are the same as without it.
[[nodiscard]] Result<SplitMergeStats> split_and_merge(std::span<const Eigen::Vector3d> points,
                                                      const SplitMergeParams& params,
                                                      Bounded<Segment>& out,
                                                      std::span<double> axis_values) noexcept;

/// A least-squares line's centroid, direction and extent (fit_line's figures without the
/// distances).
struct LineExtent {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  double t_min = 0.0;
  double t_max = 0.0;

  [[nodiscard]] Eigen::Vector3d at(double t) const noexcept { return centroid + t * direction; }
};

/// The extent of `points` along a known axis (kAxisValues values as split_and_merge gives
/// them): with the axis fit_line would find, the same centroid, direction, t_min and t_max bit
/// for bit, without refitting. Errors: empty_input for fewer than two points or values,
/// numeric_failure for a non-finite axis (NaN: not known).
[[nodiscard]] Result<LineExtent> line_extent(std::span<const Eigen::Vector3d> points,
                                             std::span<const double> axis) noexcept;

}  // namespace marvel::core::features
