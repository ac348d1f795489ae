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

/// Robot turning in place (2.3.5): each view's rotation from the previous one measured from
/// the left images instead of taken from the odometry.
struct TurnParams {
  /// Off (turntable): each view's heading is the one add() is given. On: add() is given the
  /// odometry's heading, and the rotation from the previous view is measured from the
  /// significant vertical edges of the two left images, else from their zero-crossing profiles,
  /// else, for a step with a bare view, from the two views' weak-crossing profiles
  /// (rotation.bare), else left to the odometry (features::measure_view_rotation_or_odometry);
  /// finish() closes the loop (close_loop) and places every view at the sum of the rotations before
  /// it.
  bool measure = false;
  /// The views cover one full turn (the board's views x step_angle_deg = 360): finish() also
  /// measures the step from the last view back to the first (its odometry rotation is the full
  /// turn minus the rotations so far), then shares what the measured steps leave of the full
  /// turn among the unmeasured ones (features::close_turn_loop). An inconsistent closure
  /// changes nothing and is reported (DataSetBuilder::loop_closure()).
  bool close_loop = true;
  features::ImageEdgeParams image_edges{};
  features::IntervalMatchParams rotation{};
  features::LoopClosureParams closure{};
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
  TurnParams turn{};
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
  /// The heading given to add(); with TurnParams::measure the sum of the rotations so far
  /// (finish() may still change it by the loop closure: view_headings()).
  double heading_deg = 0.0;
  /// TurnParams::measure: the rotation from the previous view (view 0: none, rotation 0,
  /// `measured` false), and the image edges of the view's left image.
  features::ViewRotation rotation{0.0, false, features::RotationSource::odometry};
  features::ImageEdgeStats image_edges{};
  /// TurnParams::measure: the view's left image is bare (features::is_bare_view); the weak
  /// passes match() ran (this view's and, when the previous view had none, the previous one's)
  /// and the crossings that voted in this view's weak profile (0 when not built).
  bool bare_view = false;
  std::uint32_t weak_passes = 0;
  std::uint32_t weak_crossings = 0;
};

/// Builds one data set in an arena's storage. Usage: begin(); for each view match(),
/// extract(), add() (the caller times each step: the core reads no clock); finish(). Every step
/// works in the arena only, so the chain allocates nothing. Not thread-safe (one arena).
/// The data set's edges stay in their own view's frame until finish() rotates each by its
/// view's heading (so the loop closure of a robot's turn can still move the views).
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
        interval_scratch_(arena.features.interval_match_scratch()),
        view_edges_(arena.features.view_edges),
        first_image_edges_(arena.features.first_image_edges),
        previous_image_edges_(arena.features.previous_image_edges),
        current_image_edges_(arena.features.current_image_edges),
        first_profile_(arena.features.first_profile),
        previous_profile_(arena.features.previous_profile),
        current_profile_(arena.features.current_profile),
        weak_points_(arena.features.weak_points),
        weak_contours_(arena.features.weak_contours),
        first_weak_{arena.features.turn_left_images[0], &arena.features.weak_profiles[0]},
        previous_weak_{arena.features.turn_left_images[1], &arena.features.weak_profiles[1]},
        current_weak_{arena.features.turn_left_images[2], &arena.features.weak_profiles[2]},
        view_headings_(arena.features.view_headings),
        view_rotations_(arena.features.view_rotations),
        data_set_edges_(arena.features.data_set_edges),
        grid_cells_(arena.features.grid_cells),
        data_set_(arena.features.data_set) {}

  /// Starts a new data set (clears the previous one). invalid_argument for bad parameters
  /// (including a negative or non-finite max_position_uncertainty_ft).
  [[nodiscard]] Result<void> begin() noexcept;

  /// Step 1 of a view: matches the pair (Ch. 3) into the arena's match list. With
  /// TurnParams::measure also the left image's edges and profile for the rotation measurement
  /// (features::build_turn_view) and, when this view or the previous one is bare, the weak
  /// profiles of both (features::build_weak_profile; the left image is kept for that).
  [[nodiscard]] Result<void> match(ConstImageU8 left, ConstImageU8 right) noexcept;
  /// Step 2: the view's significant vertical edges (2.3.4), in its own frame.
  [[nodiscard]] Result<void> extract() noexcept;
  /// Step 3: the view's edges, tagged with the view's index, into the data set, to be rotated
  /// by its heading (degrees counter-clockwise from the first view, 2.3.5). With
  /// TurnParams::measure `heading_deg` is the odometry's, and the rotation from the previous
  /// view is measured here (from what match() kept of the pair's left image) around the
  /// odometry's rotation, the difference of the two headings taken modulo 360 into
  /// [-180, 180] (an odometry or stage that reports its heading modulo 360). Returns the
  /// view's report. Errors: invalid_argument (before begin(), after finish(), a non-finite
  /// heading), capacity_exceeded beyond the profile's max_views.
  [[nodiscard]] Result<ViewReport> add(double heading_deg) noexcept;

  /// Places the views (TurnParams::measure: the closing step and the loop closure first),
  /// rotates the data set's edges into the first view's frame and projects them to the floor
  /// grid (4.2-4.4) with build_data_set(). Empty sets are valid (the stats say so); errors from
  /// the grid stage are passed on. A second call only projects again.
  [[nodiscard]] Result<features::FloorGridStats> finish() noexcept;

  /// Heading of each view added, degrees from the first view: after finish() the ones the data
  /// set was built with.
  [[nodiscard]] std::span<const double> view_headings() const noexcept {
    return view_headings_.items();
  }
  /// TurnParams::measure: per view k >= 1 the rotation from view k - 1 at index k - 1, and
  /// after finish() with close_loop the step from the last view back to the first at the end
  /// (loop closure applied).
  [[nodiscard]] std::span<const features::ViewRotation> view_rotations() const noexcept {
    return view_rotations_.items();
  }
  /// The loop closure of the last finish() (TurnParams::measure and close_loop with at least
  /// two views; otherwise steps 0).
  [[nodiscard]] const features::LoopClosure& loop_closure() const noexcept { return closure_; }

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
  features::IntervalMatchScratch interval_scratch_;
  Bounded<features::VerticalEdge>& view_edges_;
  Bounded<features::ImageEdge>& first_image_edges_;
  Bounded<features::ImageEdge>& previous_image_edges_;
  Bounded<features::ImageEdge>& current_image_edges_;
  features::ViewProfile& first_profile_;
  features::ViewProfile& previous_profile_;
  features::ViewProfile& current_profile_;
  Bounded<EdgePoint>& weak_points_;
  Bounded<stereo::EdgeContour>& weak_contours_;
  /// Robot turning: one view's copy of its left image and its weak-crossing profile.
  struct WeakSlot {
    std::span<std::uint8_t> pixels;
    features::ViewProfile* profile = nullptr;
    int width = 0;
    int height = 0;
    std::uint32_t view = 0;  ///< The view it holds.
    bool bare = false;       ///< The view is bare (features::is_bare_view).
    bool built = false;      ///< `profile` is this view's weak profile.
  };
  WeakSlot first_weak_;
  WeakSlot previous_weak_;
  WeakSlot current_weak_;
  Bounded<double>& view_headings_;
  Bounded<features::ViewRotation>& view_rotations_;
  Bounded<features::VerticalEdge>& data_set_edges_;
  std::span<features::GridCell> grid_cells_;
  Bounded<features::DataPoint>& data_set_;
  ViewReport current_{};
  features::LoopClosure closure_{};
  double previous_reported_deg_ = 0.0;  ///< The heading add() was given for the last view.
  std::uint32_t views_ = 0;
  bool begun_ = false;
  bool placed_ = false;  ///< finish() has rotated the edges into the first view's frame.

  [[nodiscard]] Result<void> build_turn_view(ConstImageU8 left) noexcept;
  /// Builds the slot's weak profile from its left image unless it is built; returns the passes
  /// run (0 or 1).
  [[nodiscard]] Result<std::uint32_t> build_weak(WeakSlot& slot) noexcept;
  [[nodiscard]] static features::TurnViewFeatures turn_features(
      const Bounded<features::ImageEdge>& edges, const features::ViewProfile& profile,
      const WeakSlot& weak) noexcept;
  void measure_rotation(double heading_deg) noexcept;
  void close_loop() noexcept;
};

}  // namespace marvel::core::pipeline
