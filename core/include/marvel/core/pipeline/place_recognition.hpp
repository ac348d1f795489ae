// Which place is this? (thesis Ch. 6, 7, 9, 10): a floor data set recognised against the
// candidate models of the topological map, then the recognised model updated or a new model
// created, and the traversal recorded. One piece of code for the firmware's mission and the
// evaluation's online runs over real data.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "marvel/core/arena.hpp"
#include "marvel/core/bounded.hpp"
#include "marvel/core/error.hpp"
#include "marvel/core/features/floor_grid.hpp"
#include "marvel/core/model/database.hpp"
#include "marvel/core/model/topological_map.hpp"
#include "marvel/core/model/update.hpp"
#include "marvel/core/pipeline/data_set_builder.hpp"
#include "marvel/core/pipeline/place_workspace.hpp"
#include "marvel/core/recognition/database.hpp"
#include "marvel/core/recognition/params.hpp"
#include "marvel/core/recognition/recognise.hpp"

namespace marvel::core::pipeline {

/// Parameters: recognition (Ch. 5-6, thesis defaults), model update (Ch. 7), and the candidate
/// policy.
struct PlaceParams {
  recognition::RecognitionParams recognition{};
  model::UpdateParams update{};
  /// Ch. 6: the candidates are the current place and its neighbours in the map. When none of
  /// them passes, every other model is tried before the data set is declared a new place.
  bool widen_when_unrecognised = true;
  /// Ch. 6 read literally: "none passes" includes a first round that only nearly passed (10.2's
  /// near misses): every other model is tried then too, and a pass there decides. False: a near
  /// miss among the current place and its neighbours ends the search as ambiguous.
  bool widen_after_near_miss = false;
  /// Whether ambiguous data (10.2) leaves the robot lost (the next data set tests every model).
  bool lost_after_ambiguous = true;
  /// Also refine from the identity transform (data and model frames assumed to coincide). With
  /// recognition.line_alignments = false this is the evaluation's baseline.
  bool identity_seed = false;
  /// An ambiguous search is decided for the one passing contender whose robot pose lies within
  /// these limits of the caller's seed for that model (the location estimate, 10.1).
  double prior_gate_ft = 3.0;
  double prior_gate_rad = 0.1745;  ///< 10 deg.
  /// When several passing contenders agree with their seeds (within the prior gate), they are
  /// one place modelled twice (a model made after an earlier miss): decided for the best of
  /// them (most model weight matched, then most data; 5.3's choice of the best match). False:
  /// only a single agreeing contender decides.
  bool best_of_agreeing = false;
};

/// Recognition parameters for data sets whose points lie where `position` puts them (4.3). For
/// square centres, the thesis' (8.8). For feature means (DataSetParams' default), two that the
/// thesis tied to square centres change: the refinement's stopping rule (delta_1 off, delta_2 =
/// 0.001 squared squares: each search radius iterated until S^2 has converged; the thesis'
/// delta_1 = 1 ft^2 stops after one update per radius on such data sets) and the radius of the
/// transform and recognition tests, 0.8 squares instead of 1 (8.8: 1 ft "to match the spacing
/// between the grid square centers"; a feature's measured position varies only by the stereo
/// error). The search radii stay 3, 2, 1. Measured on the thesis protocol in
/// docs/eval-protocol.md; the firmware and the evaluation both take them from here.
[[nodiscard]] recognition::RecognitionParams recognition_params_for(
    PointPosition position) noexcept;

/// A caller's prediction for one model (e.g. the location estimate's prediction of the robot's
/// pose in that model, 10.1): refined as an initial alignment after that model's line-based
/// alignments, in place of the identity seed (unless `align` is false), and used to decide an
/// ambiguous search (PlaceParams::prior_gate_ft).
struct PlaceSeed {
  model::ModelId place = model::kNoModel;
  recognition::Transform2 model_to_data{};
  /// Refine from it (10.1). False: the prediction only decides and gates (a model whose frame
  /// lies far from the estimate, where refining from the prediction would only cost time).
  bool align = true;
  /// When positive: a pass in this model whose robot pose lies farther than gate_ft, or turned
  /// by more than gate_rad, from the prediction is refused (the match contradicts the location
  /// estimate: a look-alike place, e.g. a corridor matched 90 or 180 deg around). The refused
  /// candidate counts as failed (neither a pass nor a near miss). 0: no gate.
  double gate_ft = 0.0;
  double gate_rad = 0.0;
};

/// What was decided for one data set.
enum class PlaceVerdict : std::uint8_t {
  recognised,  ///< One candidate passed: that model was updated with the data (App. B.2).
  new_place,   ///< None passed: the data set became a new model (App. B.1).
  ambiguous,   ///< Several passed or nearly passed: nothing changed (a second data set is
               ///< needed, 10.2; see recognition::combine_data_sets).
};
[[nodiscard]] std::string_view to_string(PlaceVerdict verdict) noexcept;

struct PlaceDecision {
  PlaceVerdict verdict = PlaceVerdict::new_place;
  model::ModelId place = model::kNoModel;     ///< Recognised or created model; best contender
                                              ///< when ambiguous.
  model::ModelId previous = model::kNoModel;  ///< The place before (kNoModel when lost).
  recognition::Transform2 pose{};  ///< Robot pose in the place's frame (recognised only).
  double data_fraction = 0.0;      ///< Of the chosen (or best) candidate.
  double model_fraction = 0.0;
  std::uint32_t candidates = 0;  ///< Models tested, over both rounds.
  std::uint32_t refused = 0;     ///< Passes refused by their seed's gate (PlaceSeed::gate_ft),
                                 ///< in the last round.
  std::uint32_t passed = 0;
  std::uint32_t near_misses = 0;
  bool widened = false;  ///< The second round (every model) ran.
  FixedVector<model::ModelId, recognition::kMaxContenders> contenders;
  model::UpdateStats update{};      ///< For recognised and new_place.
  recognition::ModelMatch match{};  ///< The chosen (or best) candidate's match.
  /// The candidate whose transform came closest to passing (largest product of the two
  /// fractions), whatever the verdict; kNoModel when no candidate gave a transform.
  model::ModelId closest = model::kNoModel;
  double closest_data_fraction = 0.0;
  double closest_model_fraction = 0.0;
  recognition::Transform2 closest_pose{};  ///< Its robot pose in that model's frame.
};

/// Where a step failed: the step and the core error (with the recognition detail when any).
struct PlaceError {
  enum class Step : std::uint8_t { data, recognition, update, database };
  Step step = Step::data;
  Error code = Error::invalid_argument;
  std::string_view where;  ///< Recognition's field name, if any.
  std::uint32_t index = 0xFFFFFFFFu;
};
[[nodiscard]] std::string_view to_string(PlaceError::Step step) noexcept;

/// Keeps the current place and processes data sets in the order they are taken. Allocates
/// nothing: works in the arena's recognition, model and place storage. Not thread-safe.
class PlaceRecogniser {
 public:
  template <const CapacityProfile& P>
  PlaceRecogniser(CoreArena<P>& arena, const PlaceParams& params) noexcept
      : params_(params),
        recogniser_(arena.recognition.scratch()),
        database_(arena.model.database),
        map_(arena.model.map),
        data_in_model_(arena.model.data_in_model_frame),
        updated_(arena.model.updated),
        update_scratch_(arena.model.update_scratch()),
        features_(arena.places.features),
        candidates_(arena.places.candidates),
        outcomes_(arena.places.outcomes),
        seeds_(arena.places.seeds) {}

  /// Decides the place of `data` (robot frame of the data set; Ch. 4 data points) and changes
  /// the database and map accordingly. `stamp`: the data-set counter (increasing). `seeds`: the
  /// caller's predicted alignments for some models (at most one each is used); when given, an
  /// ambiguous search with exactly one passing contender near its seed is decided for it. On
  /// error nothing was changed.
  [[nodiscard]] std::expected<PlaceDecision, PlaceError> process(
      std::span<const features::DataPoint> data, std::uint64_t stamp,
      std::span<const PlaceSeed> seeds = {}) noexcept;

  [[nodiscard]] std::optional<model::ModelId> current_place() const noexcept { return current_; }
  void set_current_place(std::optional<model::ModelId> place) noexcept { current_ = place; }
  /// The database changed behind the recogniser's back (loaded from storage): drop the caches.
  void invalidate() noexcept;

  [[nodiscard]] model::ModelDatabase& database() noexcept { return database_; }
  [[nodiscard]] const model::ModelDatabase& database() const noexcept { return database_; }
  [[nodiscard]] model::TopologicalMap& map() noexcept { return map_; }
  [[nodiscard]] const model::TopologicalMap& map() const noexcept { return map_; }
  [[nodiscard]] const PlaceParams& params() const noexcept { return params_; }

 private:
  std::expected<bool, PlaceError> search(bool neighbourhood, std::span<const PlaceSeed> seeds,
                                         PlaceDecision& d,
                                         recognition::DatabaseResult& result) noexcept;
  /// Refuses the passes that contradict their seed's gate and recomputes the verdict, the
  /// contenders and the best one from the outcomes (the first n candidates).
  void gate_passes(std::size_t n, std::span<const PlaceSeed> seeds, PlaceDecision& d,
                   recognition::DatabaseResult& result) noexcept;
  /// 10.1: the one passing contender whose pose agrees with its seed, if exactly one does.
  [[nodiscard]] std::optional<std::uint32_t> agreeing_contender(
      const recognition::DatabaseResult& result, std::span<const PlaceSeed> seeds) const noexcept;

  PlaceParams params_;
  recognition::Recogniser recogniser_;
  model::ModelDatabase& database_;
  model::TopologicalMap& map_;
  Bounded<features::DataPoint>& data_in_model_;
  Bounded<model::ModelPoint>& updated_;
  model::UpdateScratch update_scratch_;
  std::span<PlaceFeatureCache> features_;
  std::span<recognition::CandidateModel> candidates_;
  std::span<recognition::CandidateOutcome> outcomes_;
  std::span<recognition::Transform2> seeds_;
  std::optional<model::ModelId> current_;
};

}  // namespace marvel::core::pipeline
