// Recognition of a floor data set against one model: alignments, refinement, transform test
// and recognition test (thesis 5, 6.1).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "marvel/core/bounded.hpp"
#include "marvel/core/features/floor_grid.hpp"
#include "marvel/core/model/model_point.hpp"
#include "marvel/core/recognition/alignment.hpp"
#include "marvel/core/recognition/lines.hpp"
#include "marvel/core/recognition/params.hpp"
#include "marvel/core/recognition/point_index.hpp"
#include "marvel/core/recognition/refine.hpp"
#include "marvel/core/recognition/transform2.hpp"

namespace marvel::core::recognition {

/// Caller-owned storage of a Recogniser (see RecognitionWorkspace for the sizes). The
/// Recogniser keeps spans into it; it must outlive the Recogniser.
struct RecognitionScratch {
  std::span<PlanePoint> staging;         ///< max(data, model) points: inputs before indexing.
  std::span<PlanePoint> data_points;     ///< Capacity of a data set.
  std::span<std::uint32_t> data_cells;   ///< kIndexCellEntries.
  std::span<PlanePoint> model_points;    ///< Capacity of a model.
  std::span<std::uint32_t> model_cells;  ///< kIndexCellEntries.
  HoughScratch hough;                    ///< kHoughBuckets each.
  std::span<InitialAlignment> alignment_candidates;  ///< kMaxCorners^2.
  /// The data index's radius tables (PointIndex::add_radius_tables()); kRadiusSlotsPerPoint
  /// slots per data point suffice for the thesis' radii. Empty or short spans only cost speed.
  RadiusTableStorage radius_tables{};
  /// 2 x the model capacity: the refinement's matches of the current and the trial transform
  /// (refine_alignment()). Empty or short only costs speed.
  std::span<Nearest> refine_hits{};
};

/// How a match against one model ended.
enum class MatchOutcome : std::uint8_t {
  recognised,      ///< The best transform passes the recognition test (6.1).
  not_recognised,  ///< A best transform exists but fails the test.
  no_alignment,    ///< No initial alignment (too few lines, pairs or agreeing corners).
  all_rejected,    ///< Every initial alignment was rejected early (5.2).
};

[[nodiscard]] std::string_view to_string(MatchOutcome outcome) noexcept;

/// Counters of one match (every stage's work and overflow).
struct RecognitionStats {
  HoughStats model_hough{};  ///< Zero when cached model features were given.
  std::uint32_t model_lines = 0;
  std::uint32_t model_corners = 0;
  AlignmentStats alignments{};
  std::uint32_t seeds = 0;          ///< Caller-given alignments refined after the line-based ones.
  std::uint32_t seeds_dropped = 0;  ///< Beyond kMaxSeedAlignments (overflow).
  std::uint32_t rejected_early = 0;
  std::uint32_t refined = 0;
  std::uint32_t updates = 0;  ///< Least-squares updates over all alignments.
  std::array<std::uint32_t, kStopReasonCount> stops{};  ///< Radius passes by stop reason.
};

/// What the transform test ranks (5.3, App. A): more matched model weight is better, then a
/// smaller S^2, then more matched data points, then the earlier alignment.
struct AlignmentScore {
  double matched_weight = 0.0;
  double variance_ft2 = 0.0;
  std::uint32_t matched_data = 0;
  std::uint32_t order = 0;
};

/// Whether `a` ranks before `b` under the transform test.
[[nodiscard]] bool better(const AlignmentScore& a, const AlignmentScore& b) noexcept;

/// The recognition test of 6.1 (inclusive thresholds).
[[nodiscard]] bool passes_recognition_test(double data_fraction, double model_fraction,
                                           const RecognitionParams& params) noexcept;
/// Fails the test but is within near_miss_margin of both thresholds (6.1, 10.2).
[[nodiscard]] bool is_near_miss(double data_fraction, double model_fraction,
                                const RecognitionParams& params) noexcept;

/// The result of recognition against one model.
struct ModelMatch {
  MatchOutcome outcome = MatchOutcome::no_alignment;
  Transform2 model_to_data{};  ///< The best transform (valid unless no_alignment/all_rejected).
  Transform2 robot_pose{};     ///< The robot's pose in the model frame (robot_pose_in_model()).
  double matched_model_weight = 0.0;  ///< At the recognition radius.
  double model_weight = 0.0;          ///< Total weight of the model.
  double model_fraction = 0.0;
  std::uint32_t matched_model_points = 0;
  std::uint32_t model_points = 0;
  std::uint32_t matched_data = 0;  ///< Data points with a model point within the radius.
  std::uint32_t data_points = 0;
  double data_fraction = 0.0;
  double variance_ft2 = 0.0;         ///< S^2 at the recognition radius.
  std::uint32_t best_alignment = 0;  ///< Rank of the winning alignment (seeds follow the
                                     ///< line-based ones).
  RecognitionStats stats{};

  [[nodiscard]] bool has_transform() const noexcept {
    return outcome == MatchOutcome::recognised || outcome == MatchOutcome::not_recognised;
  }
  [[nodiscard]] bool recognised() const noexcept { return outcome == MatchOutcome::recognised; }
};

/// Recognition of one data set against models (Ch. 5). set_data() validates and indexes the
/// data set and computes its lines once; match() then recognises it against any number of
/// models. Allocates nothing; time bounded by the capacities and parameters. Not thread-safe
/// (one instance per thread, each with its own scratch).
class Recogniser {
 public:
  explicit Recogniser(RecognitionScratch scratch) noexcept : scratch_(scratch) {}

  /// Takes `params` (validated) and the data set (copied and indexed). Errors: the params'
  /// validate() error; empty_input ("data"); capacity_exceeded ("data", index = size) when it
  /// is larger than the scratch; invalid_argument ("data.x_ft", "data.y_ft", "data.weight" with
  /// the point's index) for a coordinate that is not finite or beyond 10^6 ft, or a weight not
  /// in (0, 1]; invalid_argument
  /// ("scratch.*") for short scratch spans. After an error no data set is held.
  [[nodiscard]] RecognitionResult<void> set_data(std::span<const features::DataPoint> data,
                                                 const RecognitionParams& params) noexcept;

  /// Computes a model's features (its lines and corners) so a caller can keep them with the
  /// model while it does not change and pass them to match(). Needs set_data() first (for the
  /// parameters). Errors as match() for the model.
  [[nodiscard]] RecognitionResult<void> compute_model_features(
      std::span<const model::ModelPoint> model, SetFeatures& out) noexcept;

  /// Recognises the data set against `model` (5.1-5.3, 6.1). `cached` (optional) are the
  /// model's features from compute_model_features() with the same parameters; `seeds` are extra
  /// initial alignments refined after the line-based ones (e.g. from odometry, 10.1; at most
  /// kMaxSeedAlignments, more are counted as dropped). Errors: not_found ("data") without a data
  /// set; empty_input ("model"); capacity_exceeded ("model", index = size); invalid_argument
  /// ("model.x_ft", "model.y_ft", "model.weight" with the point's index) for a coordinate that
  /// is not finite or beyond 10^6 ft, or a non-positive or non-finite weight. A model without lines
  /// or agreeing corners is not an error: the outcome says no_alignment.
  [[nodiscard]] RecognitionResult<ModelMatch> match(
      std::span<const model::ModelPoint> model, const SetFeatures* cached = nullptr,
      std::span<const Transform2> seeds = {}) noexcept;

  [[nodiscard]] bool has_data() const noexcept { return has_data_; }
  [[nodiscard]] const RecognitionParams& params() const noexcept { return params_; }
  [[nodiscard]] const SetFeatures& data_features() const noexcept { return data_features_; }
  [[nodiscard]] const PointIndex& data_index() const noexcept { return data_index_; }
  /// The initial alignments of the last match() (line-based ones only), best first.
  [[nodiscard]] std::span<const InitialAlignment> last_alignments() const noexcept {
    return alignments_.items();
  }

 private:
  RecognitionResult<void> index_model(std::span<const model::ModelPoint> model) noexcept;

  RecognitionScratch scratch_;
  RecognitionParams params_{};
  bool has_data_ = false;
  PointIndex data_index_{};
  PointIndex model_index_{};
  SetFeatures data_features_{};
  SetFeatures model_features_{};
  FixedVector<InitialAlignment, kMaxTopAlignments> alignments_;
};

}  // namespace marvel::core::recognition
