// The thesis' evaluation protocol (Ch. 8) on the simulated world: the recorded tour's 37 visits
// become data sets, Rooms 913/914/915 get Models 1..12 by the model update (Ch. 7) and 9PR one
// model, and every model is tested against every data set not used to build it (the 1059 trials
// of 8.1). The trials keep their fractions so the thresholds can be re-applied afterwards
// (8.2), their pose errors (8.3), and the protocol is repeated per grid size (8.5), per update
// parameter set (8.7) and followed for Room 914's crate (8.6). See docs/eval-protocol.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <expected>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "marvel/core/features/floor_grid.hpp"
#include "marvel/core/features/vertical_edges.hpp"
#include "marvel/core/model/model_point.hpp"
#include "marvel/core/model/update.hpp"
#include "marvel/core/pipeline/data_set_builder.hpp"
#include "marvel/core/recognition/params.hpp"
#include "marvel/core/recognition/transform2.hpp"

namespace marvel::eval {

using core::recognition::Transform2;

/// The recognition parameters of the protocol's data points (PointPosition::feature_mean), the
/// firmware's too: core::pipeline::recognition_params_for. The thesis' except the refinement's
/// stopping rule (delta_1 off, delta_2 = 0.001 squared squares) and the radius of the transform
/// and recognition tests, 0.8 squares instead of 1 (0.8 ft holds 98.8 % of the same-room
/// matches within 1 ft at the true pose). See docs/eval-protocol.md.
[[nodiscard]] core::recognition::RecognitionParams sim_recognition_params() noexcept;

struct SimProtocolOptions {
  /// The tour written by `marvel-render tour`: <tour_dir>/<room>/visit-NN.
  std::filesystem::path tour_dir;
  /// The scene files (for Room 914's crate, 8.6); empty skips the crate study.
  std::filesystem::path scenes_dir;
  /// Grid sizes to run the trials at (8.5). The first one is the main run (thesis: 1 ft).
  std::vector<double> grid_sizes_ft{1.0, 0.5, 2.0, 3.0};
  /// Fewer update-parameter sets in the 8.7 sweep (rise times 1, 4, 8 x hysteresis 1, 3, 5
  /// instead of 1..8 x 1..5), for quick runs.
  bool quick = false;
  /// Recognition parameters of every trial and model update; grid_size_ft is replaced by each
  /// run's grid size. Default: sim_recognition_params().
  core::recognition::RecognitionParams recognition = sim_recognition_params();
  /// Edges with more position uncertainty are left out of the data sets (0 keeps all, the
  /// thesis; core/pipeline/data_set_builder.hpp).
  double max_position_uncertainty_ft = core::pipeline::DataSetParams{}.max_position_uncertainty_ft;
  /// Where each data point lies in its grid square (core/pipeline/data_set_builder.hpp).
  core::pipeline::PointPosition point_position = core::pipeline::PointPosition::feature_mean;
  /// The vertical-edge stage of every data set (core/features/vertical_edges.hpp). Default: the
  /// core's defaults, as DataSetBuilder uses them.
  core::features::VerticalEdgeParams vertical{};
};

/// Progress: a short description of the step being started.
using SimProgress = std::function<void(const std::string&)>;

/// One visit of the tour.
struct SimVisit {
  std::string room;  ///< The manifest's [truth] room ("914").
  int visit = 0;     ///< 1-based, from the directory name visit-NN.
  std::filesystem::path directory;
  /// True pose of the rig at home in the room frame (feet, radians): maps the visit's data
  /// frame into the room frame.
  Transform2 true_pose{};
  /// The data set's vertical edges (first view's frame), from which every grid size is made.
  std::vector<core::features::VerticalEdge> edges;
  std::uint32_t views = 0;
};

/// One recognition trial: a model against a data set not used to build it.
struct Trial {
  std::size_t model_room = 0;  ///< Index into SimGridRun::rooms.
  int model_number = 0;        ///< k: built from the room's data sets 1..k.
  std::size_t data_visit = 0;  ///< Index into SimProtocolResult::visits.
  bool same_room = false;
  bool has_transform = false;  ///< False: no alignment survived (fractions are 0).
  double data_fraction = 0.0;
  double model_fraction = 0.0;
  bool recognised = false;         ///< At the thesis thresholds (model 50 %, data 80 %).
  Transform2 robot_pose{};         ///< Estimated pose of the data frame in the model frame.
  Transform2 true_pose{};          ///< True pose of the data frame in the model frame (same room).
  double position_error_ft = 0.0;  ///< Same room with a transform only.
  double heading_error_deg = 0.0;
};

/// The models of one room at one grid size and update parameter set.
struct RoomModels {
  std::string room;
  std::vector<std::size_t> visits;  ///< Indices into SimProtocolResult::visits, visit order.
  /// models[k-1] is Model k (k = 1..visits.size()), in the frame of the room's first visit.
  std::vector<std::vector<core::model::ModelPoint>> models;
  /// Pose of data set k's frame in the model frame used for Model k (k >= 2; [0] is identity).
  std::vector<Transform2> update_poses;
  /// Data sets k >= 2 not recognised against Model k-1, brought in by the true transform.
  std::vector<int> truth_fallbacks;
};

/// The trials at one grid size.
struct SimGridRun {
  double grid_size_ft = 1.0;
  std::vector<std::vector<core::features::DataPoint>> data;  ///< Per visit.
  std::vector<RoomModels> rooms;
  std::vector<Trial> trials;
  double seconds = 0.0;
};

/// One (rise time, hysteresis, weight function) of the 8.7 sweep: Room 914's Model 12.
struct UpdateVariant {
  core::model::UpdateParams params;
  std::vector<core::model::ModelPoint> final_model;
  int truth_fallbacks = 0;
};

/// Room 914's crate (8.6): model weight in its first and second footprint per model number.
struct CrateStudy {
  bool available = false;
  std::string note;  ///< Why not available, or what was measured.
  int appears_at_visit = 0;
  int moved_at_visit = 0;
  std::vector<core::features::DataPoint> old_footprint;  ///< Polygon, model frame (weight 1).
  std::vector<core::features::DataPoint> new_footprint;
  /// Per model number 1..12: summed weight and point count in each footprint.
  std::vector<double> old_weight, new_weight;
  std::vector<int> old_points, new_points;
};

/// False positives / negatives of one set of trials.
struct TrialCounts {
  int trials = 0;
  int same_room = 0;        ///< Correct recognition possible.
  int false_negatives = 0;  ///< Same room, not accepted.
  int false_positives = 0;  ///< Different room, accepted.
  int true_positives = 0;
  [[nodiscard]] double fn_rate_same() const noexcept {
    return same_room > 0 ? static_cast<double>(false_negatives) / same_room : 0.0;
  }
  [[nodiscard]] double fn_rate_all() const noexcept {
    return trials > 0 ? static_cast<double>(false_negatives) / trials : 0.0;
  }
};

/// Localisation over accepted same-room trials (8.3).
struct LocalisationStats {
  int accepted = 0;
  double median_ft = 0.0, max_ft = 0.0;
  double median_deg = 0.0, max_deg = 0.0;
};

/// The headline figures (the main grid size, the thesis thresholds) and the bars.
struct SimSummary {
  double grid_size_ft = 1.0;
  int visits = 0;
  int trials = 0;
  int same_room_trials = 0;
  int false_positives = 0;
  int false_negatives = 0;
  double fn_rate_model1 = 0.0;           ///< Model 1 trials, of those with the same room.
  double max_fn_rate_from_model5 = 0.0;  ///< Worst over Models 5..11.
  double fn_rate_from_model5 = 0.0;      ///< Pooled over Models 5..11.
  int lowest_model_threshold_pct = 0;    ///< Lowest with no false positive at data 80 %.
  int lowest_data_threshold_pct = 0;     ///< Lowest with no false positive at model 50 %.
  LocalisationStats localisation;
  int truth_fallbacks = 0;  ///< Model updates that used the true transform.
  double seconds_data_sets = 0.0;
  double seconds_total = 0.0;
  // The bars (pass = true).
  bool bar_no_false_positive = false;
  bool bar_fn_model1 = false;            ///< <= 14 %.
  bool bar_fn_from_model5 = false;       ///< <= 5 % for every model number from 5 on.
  bool bar_localisation_median = false;  ///< Median within 0.5 ft and 3 deg.
  bool bar_localisation_max = false;     ///< Every accepted trial within 1 ft and 10 deg.
};

struct SimProtocolResult {
  /// The options' recognition parameters and point position the run used.
  core::recognition::RecognitionParams recognition{};
  core::pipeline::PointPosition point_position = core::pipeline::PointPosition::feature_mean;
  double max_position_uncertainty_ft = 0.0;
  std::vector<SimVisit> visits;
  std::vector<SimGridRun> grids;  ///< In options.grid_sizes_ft order.
  std::vector<UpdateVariant> update_variants;
  CrateStudy crate;
  SimSummary summary;
};

/// Runs the whole protocol. Errors name the visit directory or file at fault.
[[nodiscard]] std::expected<SimProtocolResult, std::string> run_sim_protocol(
    const SimProtocolOptions& options, const SimProgress& progress = {});

// ---- pure pieces (unit-tested) ----

/// The recognition test of 6.1 re-applied to a kept trial (inclusive thresholds, fractions).
[[nodiscard]] bool accepted(const Trial& trial, double min_model_fraction,
                            double min_data_fraction) noexcept;

/// Counts per model number: result[k-1] for Model k, k = 1..max model number of the trials.
[[nodiscard]] std::vector<TrialCounts> counts_per_model(const std::vector<Trial>& trials,
                                                        double min_model_fraction,
                                                        double min_data_fraction);
/// Counts over all trials.
[[nodiscard]] TrialCounts count_trials(const std::vector<Trial>& trials, double min_model_fraction,
                                       double min_data_fraction);

/// The lowest model threshold (whole percent, 0..101) at `min_data_fraction` with no false
/// positive; 101 when even 100 % lets one through.
[[nodiscard]] int lowest_model_threshold_pct(const std::vector<Trial>& trials,
                                             double min_data_fraction);
/// The lowest data threshold (whole percent, 0..101) at `min_model_fraction` with no false
/// positive.
[[nodiscard]] int lowest_data_threshold_pct(const std::vector<Trial>& trials,
                                            double min_model_fraction);

/// The true pose of data frame `data_home` in model frame `model_home` (both room-frame poses).
[[nodiscard]] Transform2 true_pose_in_model(const Transform2& model_home,
                                            const Transform2& data_home) noexcept;
/// Position (ft) and heading (deg, |wrapped|) error of an estimated pose against the truth.
struct PoseError {
  double position_ft = 0.0;
  double heading_deg = 0.0;
};
[[nodiscard]] PoseError pose_error(const Transform2& estimated, const Transform2& truth) noexcept;

/// Localisation statistics over the accepted same-room trials at the given thresholds.
[[nodiscard]] LocalisationStats localisation_stats(const std::vector<Trial>& trials,
                                                   double min_model_fraction,
                                                   double min_data_fraction);

/// The summary of a run (the first grid run; thresholds of the thesis).
[[nodiscard]] SimSummary summarise(const SimProtocolResult& result);

}  // namespace marvel::eval
