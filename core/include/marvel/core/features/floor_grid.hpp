// The floor data set (thesis 4.2-4.4): vertical-edge midpoints as occupied grid squares.
#pragma once

#include <cstdint>
#include <span>

#include "marvel/core/bounded.hpp"
#include "marvel/core/error.hpp"
#include "marvel/core/features/vertical_edges.hpp"

namespace marvel::core::features {

/// One data point of a floor data set (4.3): an occupied grid square, given by its centre in the
/// robot frame of the data set's first view (feet, x to the right, y forward), and its weight.
/// Without spreading every weight is 1 (4.4: data points are weighted equally).
struct DataPoint {
  double x_ft = 0.0;
  double y_ft = 0.0;
  double weight = 1.0;  ///< (0, 1].
};

/// Parameters of the floor-grid stage (thesis 4.3-4.4, 8.5, 8.8).
struct FloorGridParams {
  /// Side of a grid square (4.4: 1 ft in the main tests; 8.5 also uses other sizes). Squares are
  /// [i g, (i + 1) g) x [j g, (j + 1) g), so the robot sits on a square corner.
  double grid_size_ft = 1.0;
  /// The optional spreading of far, uncertain features over several squares with total weight
  /// one (end of 4.4). Off by default: the thesis' tests mark one square per vertical.
  bool spread_uncertain_features = false;
  /// A feature is spread when the floor distance between its near and far positions (disparity
  /// +1 px and -1 px) exceeds this many grid squares.
  double spread_threshold_squares = 1.0;
  /// Samples over the disparity error, which is the difference of two +-0.5 px quantisations:
  /// triangular on [-disparity_uncertainty_px, +disparity_uncertainty_px]. At most
  /// kMaxSpreadSamples.
  std::uint32_t spread_samples = 16;
  double disparity_uncertainty_px = 1.0;  ///< 2.3.3: +-1 px.
  double min_disparity_px = 0.05;         ///< Samples at or below this disparity are left out.
};

inline constexpr std::uint32_t kMaxSpreadSamples = 32;

/// Scratch entry of the stage: one (feature, square) contribution.
struct GridCell {
  std::int32_t ix = 0;
  std::int32_t iy = 0;
  double weight = 0.0;
};

/// What the stage did.
struct FloorGridStats {
  std::uint32_t features = 0;          ///< Vertical edges used.
  std::uint32_t features_spread = 0;   ///< Of those, spread over several squares.
  std::uint32_t features_invalid = 0;  ///< Non-finite or out-of-range midpoints (ignored).
  std::uint32_t cells_dropped = 0;     ///< Contributions that did not fit the scratch.
  std::uint32_t duplicates = 0;        ///< Contributions that fell in an already marked square.
  double grid_size_ft = 0.0;
};

/// Builds the data set of `edges` (all views already rotated into the first view's frame, see
/// view_assembly.hpp): each edge's midpoint marks the square containing its floor projection
/// (x, y); a square hit by several edges is marked once (4.4: no tally is kept). With spreading,
/// a far edge marks the squares its positions along the viewing ray fall into, with weights
/// from the triangular disparity error summing to one; a square's weight is the largest any
/// feature gives it (so it never exceeds one, as an unspread mark). `out` is cleared and
/// receives the squares sorted by (y, x) square index: deterministic for the same input set and
/// order-independent. Overflow is counted by `out` (and cells_dropped for the scratch).
/// Scratch: one entry per unspread edge, up to spread_samples per spread edge.
/// Errors: invalid_argument for a grid size not in (0, 100] ft, bad spreading parameters or
/// an empty scratch.
[[nodiscard]] Result<FloorGridStats> build_floor_data_set(std::span<const VerticalEdge> edges,
                                                          const FloorGridParams& params,
                                                          std::span<GridCell> scratch,
                                                          Bounded<DataPoint>& out) noexcept;

}  // namespace marvel::core::features
