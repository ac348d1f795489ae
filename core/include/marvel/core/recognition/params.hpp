// Parameters of recognition (thesis 5, 6, App. A, 8.8) and its error value.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <expected>
#include <string_view>

#include "marvel/core/error.hpp"

namespace marvel::core::recognition {

/// Compile-time bounds of the parameters that size fixed storage.
inline constexpr std::size_t kMaxSearchRadii = 8;
inline constexpr std::size_t kMaxTopLines = 16;
inline constexpr std::size_t kMaxTopLinePairs = 16;
/// Each line pair gives one direction, or four when the centre of mass is near its intersection.
inline constexpr std::size_t kMaxCorners = 4 * kMaxTopLinePairs;
/// Room for more alignments than the thesis' ten: real laser data sets have many accidental
/// corners, and the evaluation on the laser logs keeps 40.
inline constexpr std::size_t kMaxTopAlignments = 64;
/// Caller-given extra initial alignments (e.g. from odometry, thesis 10.1) per model.
inline constexpr std::size_t kMaxSeedAlignments = 8;

/// Every free parameter of recognition, with the thesis' values as defaults (Section 8.8).
/// Parameters named `*_squares` are in grid squares (multiples of grid_size_ft) because the
/// thesis ties them to the 1 ft grid spacing (8.8: "the 1.1 foot minimum distance is 10%
/// greater than the 1 foot spacing", "the smallest radius of 1 foot was chosen to match the
/// spacing between the grid square centers", the 1.5 ft bucket "avoids biasing ... toward lines
/// along the rows and columns"); `*_squares2` are squared grid squares. At the 1 ft grid they
/// are the thesis' feet. Parameters in ft or deg are physical and do not scale.
struct RecognitionParams {
  /// Side of a grid square of the data and the models (4.3-4.4; 8.5 also used 0.5, 2, 3 ft).
  double grid_size_ft = 1.0;

  // ---- 5.1.1 linear clusters (Hough bucketing of point pairs) ----
  /// Bucket size in rho (the signed perpendicular distance of the line from the origin).
  double hough_rho_bucket_squares = 1.5;
  /// Bucket size in theta (the counterclockwise angle from the x-axis to the line, [0, 180)).
  double hough_theta_bucket_deg = 5.0;
  /// Pairs closer than this are not lines (1.1 ft: no trivial lines of adjacent squares).
  double min_pair_distance_squares = 1.1;
  /// Pairs farther apart than this are not lines (10 ft: a rough locality measure).
  double max_pair_distance_ft = 10.0;
  /// Lines kept, most votes first (a data pair votes 1 x 1 for unit weights, a model pair the
  /// product of the two model weights). At most kMaxTopLines.
  std::uint32_t top_lines = 10;

  // ---- 5.1.2 initial alignments from line pairs ----
  /// Line pairs forming a smaller angle are dropped (unstable intersection points).
  double min_line_pair_angle_deg = 20.0;
  /// Line pairs kept, closest to perpendicular first. At most kMaxTopLinePairs.
  std::uint32_t top_line_pairs = 10;
  /// A pair's direction is the bisector ray in the quadrant of the (weighted) centre of mass;
  /// when the centre of mass is nearer than this to the intersection all four bisector rays are
  /// used. Not given in the thesis; the default is the rho bucket size, the uncertainty of a
  /// line's position.
  double com_near_intersection_squares = 1.5;
  /// A data corner and a model corner match when their opening angles agree within this.
  double max_pair_angle_difference_deg = 10.0;
  /// Feasibility: when both point sets are elongated (eccentricity of the fitted ellipse above
  /// this) an alignment must bring their major axes within max_major_axis_difference_deg.
  double elongated_eccentricity = 0.7;
  double max_major_axis_difference_deg = 45.0;
  /// Feasible alignments kept for refinement, best angle agreement first. At most
  /// kMaxTopAlignments.
  std::uint32_t top_alignments = 10;
  /// Whether the line-pair alignments of 5.1 are used at all. False leaves only the caller's
  /// seed alignments (the evaluation's baseline: refinement from the identity transform).
  bool line_alignments = true;
  /// Optional (not in the thesis, off by default): an alignment within this translation and
  /// rotation of a better-ranked kept one is skipped as a duplicate, so that near-copies from
  /// neighbouring Hough buckets do not fill the top ten. 0 disables.
  double duplicate_alignment_squares = 0.0;
  double duplicate_alignment_deg = 0.0;

  // ---- 5.2, App. A least-squares refinement ----
  /// Search radii, largest first (3, 2, 1 ft at the 1 ft grid).
  std::array<double, kMaxSearchRadii> search_radii_squares{3.0, 2.0, 1.0};
  std::uint32_t search_radius_count = 3;
  /// An initial alignment matching less than this fraction of the model weight at the largest
  /// radius is dropped before refinement.
  double early_reject_model_fraction = 0.5;
  /// delta_1: stop when S^2 falls below this (1 ft^2 at the 1 ft grid). Chosen in the thesis
  /// (8.8) for data and models at square centres; with points at their measured positions
  /// (pipeline::PointPosition::feature_mean) S^2 is under 1 ft^2 after the first update at
  /// every radius, so this stops each radius after one update, short of the least-squares
  /// optimum. 0 turns the test off (the simulated protocol does, docs/eval-protocol.md).
  double variance_small_squares2 = 1.0;
  /// delta_2: stop when S^2 decreases by less than this (0.1 ft^2 at the 1 ft grid).
  double variance_change_squares2 = 0.1;
  /// Bound on the updates per radius (not in the thesis: the real-time contract's iteration
  /// limit; reaching it is counted).
  std::uint32_t max_iterations_per_radius = 20;

  // ---- 5.3, 6.1 transform test and recognition test ----
  /// Radius at which the best transform is chosen and the recognition test is made (the smallest
  /// search radius, r = 1).
  double recognition_radius_squares = 1.0;
  /// Recognised when at least this fraction of the data points and of the model weight is
  /// matched (80 %, 50 %).
  double min_data_fraction = 0.8;
  double min_model_fraction = 0.5;
  /// Ch. 6 / 10.2: a model that fails but is within this margin of both thresholds is a near
  /// miss, making the verdict ambiguous (not a number in the thesis: "very close to passing").
  double near_miss_margin = 0.05;
};

/// The search radius `i` (0 = largest) in feet.
[[nodiscard]] inline double search_radius_ft(const RecognitionParams& p, std::size_t i) noexcept {
  return p.search_radii_squares[i] * p.grid_size_ft;
}

/// The recognition-test radius in feet.
[[nodiscard]] inline double recognition_radius_ft(const RecognitionParams& p) noexcept {
  return p.recognition_radius_squares * p.grid_size_ft;
}

/// An error of recognition: the code and what input it concerns. `where` names the input and
/// field ("data.x_ft", "model.weight", "params.search_radii_squares", "candidates.points", ...);
/// `index` is the offending element (point, radius or candidate), or kNoIndex.
struct RecognitionError {
  static constexpr std::uint32_t kNoIndex = 0xFFFFFFFFu;
  Error code = Error::invalid_argument;
  std::string_view where;
  std::uint32_t index = kNoIndex;
};

template <class T>
using RecognitionResult = std::expected<T, RecognitionError>;

/// Checks every parameter's range: positive sizes, radii positive and decreasing, counts within
/// the compile-time bounds, fractions in [0, 1], angles in range. The first problem is returned.
[[nodiscard]] RecognitionResult<void> validate(const RecognitionParams& params) noexcept;

}  // namespace marvel::core::recognition
