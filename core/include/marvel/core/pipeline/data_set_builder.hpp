// Images to floor data set (thesis 2.3, Ch. 3-4): the chain of core stages that turns the stereo
// pairs of one 360-degree acquisition into the data set recognition consumes. One piece of code
// for the firmware's mission, the evaluation tool and the tests.
#pragma once

#include <cstdint>
#include <span>

#include "marvel/core/arena.hpp"
#include "marvel/core/capacity.hpp"
#include "marvel/core/error.hpp"
#include "marvel/core/features/floor_grid.hpp"
#include "marvel/core/features/vertical_edges.hpp"
#include "marvel/core/features/view_assembly.hpp"
#include "marvel/core/image.hpp"
#include "marvel/core/rig.hpp"
#include "marvel/core/stereo/edges.hpp"
#include "marvel/core/stereo/matcher.hpp"

namespace marvel::core::pipeline {

/// Where the data point of an occupied grid square lies (4.3).
enum class PointPosition : std::uint8_t {
  /// The square's centre: the thesis' representation, each feature known only to within half a
  /// square (8.3 names this the first source of localisation error).
  square_centre,
  /// The mean floor position of the edge midpoints that fell into the square. The square is
  /// still marked once however many edges it holds (4.4: no tally, equal weights); only the
  /// point's position keeps what the stereo measured. Squares marked only by the spreading of a
  /// far feature (4.4) keep their centre. Not in the thesis; see docs/eval-protocol.md for what
  /// it changes (at the 1 ft grid two square centres of one feature can lie sqrt(2) ft apart,
  /// beyond the 1 ft recognition radius).
  feature_mean,
};

/// Parameters of every stage of the chain, thesis defaults except point_position.
struct DataSetParams {
  stereo::EdgeParams edges{};
  stereo::MatchParams match{};
  features::VerticalEdgeParams vertical{};
  features::FloorGridParams grid{};
  PointPosition point_position = PointPosition::feature_mean;
  /// Edges whose floor position is uncertain over more than this (the diagonal of the
  /// midpoint's uncertainty bounds of 2.3.3, i.e. the +-1 px disparity span along the viewing
  /// ray) are left out of the data set; 0 keeps every edge (the thesis). Not in the thesis: a
  /// stereo feature 30 ft or more away (disparity 3 px, bounds 25 ft long) is more likely a
  /// mismatch than a room feature, and one such point moves a small data set's centre of mass
  /// and ellipse (5.1.2: bisector quadrant and feasibility check) enough to lose every correct
  /// initial alignment. 10 ft is the thesis' locality of the line finding (5.1.1: point pairs at
  /// most 10 ft apart); it keeps every in-room edge of the simulated tour.
  double max_position_uncertainty_ft = 10.0;
};

/// The floor data set of `edges` (4.2-4.4): features::build_floor_data_set() with `grid`, then
/// each point placed as `position` says. `out` is sorted by square as build_floor_data_set()
/// leaves it; errors are its errors. Time: O(points x edges) for feature_mean.
[[nodiscard]] Result<features::FloorGridStats> build_data_set(
    std::span<const features::VerticalEdge> edges, const features::FloorGridParams& grid,
    PointPosition position, std::span<features::GridCell> scratch,
    Bounded<features::DataPoint>& out) noexcept;

/// The thesis defaults with the rig's calibrated centre offsets in the matcher (vertical and
/// horizontal differences of the image centres, 2.4) and the board's grid size (4.3, 8.5).
/// invalid_argument for a rig without a positive image size, focal length, pixel size and
/// baseline, or a grid size outside (0, 100] ft.
[[nodiscard]] Result<DataSetParams> data_set_params_for(const StereoRig& rig,
                                                        double grid_size_ft) noexcept;

/// What one view contributed.
struct ViewReport {
  stereo::MatchStats match{};
  features::VerticalEdgeStats vertical{};
  std::uint32_t matched_edgels = 0;
  std::uint32_t vertical_edges = 0;   ///< Added to the data set.
  std::uint32_t uncertain_edges = 0;  ///< Left out (DataSetParams::max_position_uncertainty_ft).
  double heading_deg = 0.0;
};

/// Builds one data set in an arena's storage. Usage: begin(); for each view match(),
/// extract(), add() (the caller times each step: the core reads no clock); finish(). Every step
/// works in the arena only, so the chain allocates nothing. Not thread-safe (one arena).
class DataSetBuilder {
 public:
  /// Views into `arena` (which must outlive the builder). The parameters are validated by
  /// begin().
  template <const CapacityProfile& P>
  DataSetBuilder(CoreArena<P>& arena, const StereoRig& rig, const DataSetParams& params) noexcept
      : rig_(rig),
        params_(params),
        matcher_(params.edges, params.match),
        stereo_(arena.stereo.view()),
        matches_(arena.matches),
        vertical_scratch_(arena.features.vertical_edge_scratch()),
        view_edges_(arena.features.view_edges),
        data_set_edges_(arena.features.data_set_edges),
        grid_cells_(arena.features.grid_cells),
        data_set_(arena.features.data_set) {}

  /// Starts a new data set (clears the previous one). invalid_argument for bad parameters
  /// (including a negative or non-finite max_position_uncertainty_ft).
  [[nodiscard]] Result<void> begin() noexcept;

  /// Step 1 of a view: matches the pair (Ch. 3) into the arena's match list.
  [[nodiscard]] Result<void> match(ConstImageU8 left, ConstImageU8 right) noexcept;
  /// Step 2: the view's significant vertical edges (2.3.4), in its own frame.
  [[nodiscard]] Result<void> extract() noexcept;
  /// Step 3: the view's edges rotated by its heading (degrees counter-clockwise from the first
  /// view, 2.3.5) into the data set. Returns the view's report.
  [[nodiscard]] Result<ViewReport> add(double heading_deg) noexcept;

  /// Projects the data set's edges to the floor grid (4.2-4.4) with build_data_set(). Empty
  /// sets are valid (the stats say so); errors from the grid stage are passed on.
  [[nodiscard]] Result<features::FloorGridStats> finish() noexcept;

  /// The data set of the last finish(): what recognition consumes.
  [[nodiscard]] std::span<const features::DataPoint> data_set() const noexcept {
    return data_set_.items();
  }
  /// Vertical edges of the current data set, first view's frame.
  [[nodiscard]] std::span<const features::VerticalEdge> data_set_edges() const noexcept {
    return data_set_edges_.items();
  }
  /// Matched edgels of the last matched view.
  [[nodiscard]] std::span<const MatchedEdgel> matches() const noexcept { return matches_.items(); }
  [[nodiscard]] std::uint32_t views() const noexcept { return views_; }
  /// Data points and edges that did not fit their capacity, over the whole data set.
  [[nodiscard]] std::uint32_t dropped() const noexcept {
    return data_set_.dropped() + data_set_edges_.dropped();
  }
  [[nodiscard]] const DataSetParams& params() const noexcept { return params_; }

 private:
  StereoRig rig_;
  DataSetParams params_;
  stereo::StereoMatcher matcher_;
  stereo::StereoWorkspaceView stereo_;
  Bounded<MatchedEdgel>& matches_;
  features::VerticalEdgeScratch vertical_scratch_;
  Bounded<features::VerticalEdge>& view_edges_;
  Bounded<features::VerticalEdge>& data_set_edges_;
  std::span<features::GridCell> grid_cells_;
  Bounded<features::DataPoint>& data_set_;
  ViewReport current_{};
  std::uint32_t views_ = 0;
  bool begun_ = false;
};

}  // namespace marvel::core::pipeline
