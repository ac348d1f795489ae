// The online loop of MARVEL over real laser logs, scored against the logs' corrected poses.
#pragma once

#include <cstdint>
#include <expected>
#include <string>
#include <vector>

#include "laser_data_sets.hpp"
#include "marvel/core/pipeline/place_recognition.hpp"
#include "marvel/core/transform2.hpp"

namespace marvel::eval {

/// How decisions are scored. Every data set and model point is placed in the world with the
/// log's corrected poses (the truth); "overlap" of a data set with a model is the fraction of
/// the data set's points that lie within `match_squares` grid squares of a model point.
struct LaserScoring {
  /// Distance (grid squares) within which a data point and a model point, both placed with the
  /// true poses, are the same feature: 1.5 squares, the recognition radius plus the
  /// quantisation of two unrelated grids.
  double match_squares = 1.5;
  /// A data set is a true revisit when, for some model existing at that time, the recognition
  /// test (6.1, the same thresholds as recognition) passes at the TRUE transform: recognition
  /// was possible (the thesis' "trials with correct recognition possible"). A looser count,
  /// data overlap of at least this much, is reported beside it.
  double loose_revisit_overlap = 0.5;
  /// A recognition is of the right place when the recognised model overlaps the data set by at
  /// least this much; below, it is a false positive (the model's place is elsewhere).
  double correct_overlap = 0.3;
  /// A recognition of the right place is correct when its pose (the robot's pose in the model
  /// frame) is within these limits of the true one; beyond either it is a wrong-pose
  /// recognition (e.g. a corridor matched 180 deg around), which counts against the
  /// no-false-positive goal: the model update then merges the data set at that wrong pose.
  /// 1 m is 3.3 squares of the 1 ft grid, beyond the largest search radius (3 squares) from
  /// which the refinement can pull a match in; 15 deg moves a point 3.5 m away (the data
  /// sets' window) by 0.92 m, the same distance. Correct recognitions' errors are a few tenths
  /// of a metre and under 10 deg (docs/recognition.md).
  double wrong_pose_position_m = 1.0;
  double wrong_pose_heading_deg = 15.0;
};

/// The loop around recognition (thesis Ch. 6, 10.1-10.2): a location estimate kept with the
/// odometry between data sets, and ambiguous data sets combined with the next one. The logs
/// carry only corrected poses (their ODOM lines are corrected too), so the odometry is the
/// corrected motion between consecutive data sets with deterministic noise added.
struct LaserLoopParams {
  double odometry_noise_fraction = 0.05;  ///< Translation noise (sigma), per metre travelled.
  double odometry_noise_deg_per_m = 1.0;  ///< Heading noise (sigma, deg), per metre travelled.
  std::uint32_t noise_seed = 1;
  /// 10.2: an ambiguous data set is combined (recognition::combine_data_sets, the odometry
  /// between them) with the next data set, which is then recognised as one. With square-centre
  /// points and the seeds it removed the last false positives; with the points at their
  /// endpoints' mean and the gate (the defaults) it gains nothing (recall 1-4 points lower on
  /// intel, csail and freiburg-079, 2 higher on aces; the same false positives), so it is off
  /// (docs/recognition.md, "Location estimate").
  bool combine_ambiguous = false;
  /// The combination keeps the points' positions (one per square of the first frame, the first
  /// set's where both have one) instead of recognition::combine_data_sets' square centres: for
  /// data points at their endpoints' mean (LaserDataSetParams::endpoint_mean).
  bool combine_keeps_positions = false;
  /// PlaceParams::widen_after_near_miss: a first round (the current place and its neighbours)
  /// with only near misses goes on to every model (Ch. 6: every model is tried when none
  /// passes). The misses were mostly such single near misses at the right pose in a model of
  /// the current neighbourhood while another model of the same place, outside it, passes
  /// (docs/recognition.md).
  bool widen_after_near_miss = true;
  /// PlaceParams::best_of_agreeing: several passes that all agree with the location estimate
  /// (two models of one place, the second made after an earlier miss) are decided for the best.
  bool best_of_agreeing = true;
  /// Whether an ambiguous decision leaves the recogniser lost (every model tried next).
  bool lost_after_ambiguous = true;
  /// When lost, the current place is the model whose frame (placed where the estimate was when
  /// the model was created, re-anchored at each recognition) lies nearest the estimate, within
  /// locate_radius_m: its map neighbours are tried first (Ch. 6).
  bool locate_when_lost = true;
  /// Also the reach of the prediction as an initial alignment (the seeds below). 12 m (was
  /// 8 m): with the 5 m window and 20 m returns a data set overlaps models whose frames lie
  /// farther than 8 m away, and several false negatives were such a model, never given the
  /// prediction, while a weaker model of the place came closest (docs/recognition.md).
  double locate_radius_m = 12.0;
  /// The location estimate as a gate (PlaceSeed::gate_ft): a pass in a model whose pose lies
  /// farther from the estimate's prediction in that model than gate_sigmas standard deviations
  /// of the odometry noise accumulated since the robot was last placed in that model (the
  /// model created or recognised), plus a floor for recognition's own error, is refused. Every
  /// model gets the prediction (those within locate_radius_m also as an initial alignment).
  /// The standard deviations follow the noise model above: translation noise added in
  /// quadrature, heading noise as a random walk, and the heading error's effect on each step's
  /// displacement added linearly (first order, conservative). 0 sigmas: no gate.
  double gate_sigmas = 3.0;
  double gate_floor_m = 1.0;
  double gate_floor_deg = 10.0;
};

/// Which recognition method ran.
enum class LaserMethod : std::uint8_t {
  marvel,    ///< Line-pair initial alignments, then the least-squares refinement (Ch. 5).
  baseline,  ///< The same refinement started from the identity transform only.
};

enum class LaserOutcome : std::uint8_t {
  correct_recognition,  ///< The right place, the pose within the LaserScoring limits.
  false_positive,       ///< A model whose place is elsewhere.
  wrong_pose,           ///< The right place, the pose beyond the limits.
  false_negative,       ///< A true revisit declared new.
  correct_new,
  ambiguous,  ///< Neither accepted nor a new place (10.2: a second data set is needed).
};
[[nodiscard]] const char* to_string(LaserOutcome outcome) noexcept;

struct LaserDecision {
  std::uint32_t data_set = 0;
  core::pipeline::PlaceVerdict verdict = core::pipeline::PlaceVerdict::new_place;
  LaserOutcome outcome = LaserOutcome::correct_new;
  std::uint32_t place = 0;
  double best_overlap = 0.0;  ///< Largest overlap with a model existing before the decision.
  bool true_revisit = false;
  bool loose_revisit = false;
  /// The stricter count: the recognition test passes at the true transform with the test's own
  /// radius (1 square) instead of the scoring's match_squares.
  bool revisit_at_test_radius = false;
  /// Overlap with the recognised model (ambiguous: with the best contender).
  double chosen_overlap = 0.0;
  /// Recognised (correct or not), and ambiguous (the best contender's pose; not scored).
  double position_error_m = 0.0;
  double heading_error_deg = 0.0;
  /// Recognised: how far the recognised pose lies from the location estimate's prediction of
  /// the robot's pose in that model (distance, heading difference).
  double prior_distance_m = 0.0;
  double prior_heading_deg = 0.0;
  /// With the gate on: the gate's limits for the recognised model (not recognised: for the
  /// closest candidate).
  double gate_m = 0.0;
  double gate_deg = 0.0;
  double data_fraction = 0.0;
  double model_fraction = 0.0;
  std::uint32_t candidates = 0;
  std::uint32_t passed = 0;       ///< Candidates that passed the recognition test.
  std::uint32_t refused = 0;      ///< Passes refused by the location estimate's gate.
  std::uint32_t near_misses = 0;  ///< Candidates that nearly passed (6.1, 10.2).
  bool combined = false;          ///< Recognised as one with a second data set (10.2).
  /// Not recognised: the candidate that came closest to passing (PlaceDecision::closest), its
  /// pose error against the truth and its distance from the location estimate's prediction.
  std::uint32_t closest = 0;
  double closest_overlap = 0.0;
  double closest_error_m = 0.0;
  double closest_error_deg = 0.0;
  double closest_prior_m = 0.0;
  double closest_prior_deg = 0.0;
};

struct LaserRunSummary {
  std::size_t data_sets = 0;
  std::size_t true_revisits = 0;
  std::size_t correct_recognitions = 0;
  std::size_t false_positives = 0;
  std::size_t wrong_poses = 0;  ///< Right place, pose beyond the limits (LaserOutcome::wrong_pose).
  std::size_t false_negatives = 0;
  std::size_t correct_new = 0;
  std::size_t ambiguous = 0;
  std::size_t models = 0;
  double revisit_recall = 0.0;  ///< Correctly recognised true revisits / true revisits.
  /// True revisits recognised as the right place, whatever the pose (counting wrong-pose
  /// recognitions as correct: the scoring before the pose limits), and their share.
  std::size_t right_place_revisits = 0;
  double right_place_recall = 0.0;
  std::size_t loose_revisits = 0;
  double loose_recall = 0.0;
  /// True revisits by the stricter count (LaserDecision::revisit_at_test_radius) and the share
  /// of them correctly recognised.
  std::size_t strict_revisits = 0;
  double strict_recall = 0.0;
  double median_position_error_m = 0.0;
  double median_heading_error_deg = 0.0;
  double max_position_error_m = 0.0;
  double max_heading_error_deg = 0.0;
  double seconds = 0.0;      ///< Wall time of the loop.
  double mean_points = 0.0;  ///< Points per data set.
};

struct LaserRun {
  std::string log;
  LaserMethod method = LaserMethod::marvel;
  std::vector<LaserDecision> decisions;
  LaserRunSummary summary;
};

/// The outcome of a recognition: a false positive when `overlap` (the recognised model's data
/// overlap at the true poses) is below scoring.correct_overlap, else a wrong pose when `error`
/// (estimated against true pose in the model frame) exceeds either limit, else correct.
[[nodiscard]] LaserOutcome score_recognition(double overlap, const core::PoseDifference& error,
                                             const LaserScoring& scoring) noexcept;

/// Runs the online loop (recognise against the candidates of the topological map, else create
/// a model; update on success) over the data sets in time order and scores every decision.
[[nodiscard]] std::expected<LaserRun, std::string> run_laser_log(
    const std::string& log_name, const std::vector<LaserDataSet>& sets, LaserMethod method,
    const LaserScoring& scoring, double grid_size_ft, const LaserLoopParams& loop = {});

}  // namespace marvel::eval
