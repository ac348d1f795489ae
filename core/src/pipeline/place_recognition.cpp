// Which place is this? (see place_recognition.hpp).
#include "marvel/core/pipeline/place_recognition.hpp"

#include <array>

#include "marvel/core/model/transform.hpp"

namespace marvel::core::pipeline {

namespace cr = recognition;
namespace cm = model;

std::string_view to_string(PlaceVerdict verdict) noexcept {
  switch (verdict) {
    case PlaceVerdict::recognised: return "recognised";
    case PlaceVerdict::new_place: return "new";
    case PlaceVerdict::ambiguous: return "ambiguous";
  }
  return "new";
}

std::string_view to_string(PlaceError::Step step) noexcept {
  switch (step) {
    case PlaceError::Step::data: return "data";
    case PlaceError::Step::recognition: return "recognition";
    case PlaceError::Step::update: return "model update";
    case PlaceError::Step::database: return "model database";
  }
  return "data";
}

namespace {

constexpr std::array<cr::Transform2, 1> kIdentity{};

PlaceError from(PlaceError::Step step, const cr::RecognitionError& e) noexcept {
  return {step, e.code, e.where, e.index};
}
PlaceError from(PlaceError::Step step, Error e) noexcept { return {step, e, {}, 0xFFFFFFFFu}; }

/// "place-<id>" into `buf`; returns the text.
std::string_view place_name(cm::ModelId id, std::array<char, 24>& buf) noexcept {
  constexpr std::string_view kPrefix = "place-";
  std::size_t n = 0;
  for (char c : kPrefix) buf[n++] = c;
  std::array<char, 12> digits{};
  std::size_t k = 0;
  do {
    digits[k++] = static_cast<char>('0' + id % 10);
    id /= 10;
  } while (id != 0 && k < digits.size());
  while (k > 0) buf[n++] = digits[--k];
  return {buf.data(), n};
}

}  // namespace

recognition::RecognitionParams recognition_params_for(PointPosition position) noexcept {
  recognition::RecognitionParams p;
  if (position == PointPosition::feature_mean) {
    p.variance_small_squares2 = 0.0;
    p.variance_change_squares2 = 0.001;
    p.recognition_radius_squares = 0.8;
  }
  return p;
}

void PlaceRecogniser::invalidate() noexcept {
  for (PlaceFeatureCache& f : features_) f.valid = false;
  current_.reset();
}

std::expected<bool, PlaceError> PlaceRecogniser::search(bool neighbourhood,
                                                        std::span<const PlaceSeed> seeds,
                                                        PlaceDecision& d,
                                                        cr::DatabaseResult& result) noexcept {
  const std::span<const cm::ModelRecord> models = database_.models();
  FixedVector<cm::ModelId, 64> near;
  // The current place is tested by id, not kept in `near`: a place with a full list of
  // neighbours still has itself among the candidates.
  if (neighbourhood && current_) map_.neighbours(*current_, near);
  std::size_t n = 0;
  for (std::size_t slot = 0; slot < models.size() && slot < features_.size(); ++slot) {
    const cm::ModelRecord& rec = models[slot];
    bool in_near = current_.has_value() && rec.id == *current_;
    for (cm::ModelId id : near) in_near = in_near || id == rec.id;
    if (neighbourhood && !in_near) continue;
    PlaceFeatureCache& cache = features_[slot];
    if (!cache.valid || cache.id != rec.id || cache.stamp != rec.updated_stamp) {
      cache.valid =
          recogniser_.compute_model_features(database_.points(rec), cache.features).has_value();
      cache.id = rec.id;
      cache.stamp = rec.updated_stamp;
    }
    // The extra initial alignment: the caller's seed for this model, else the identity if asked.
    std::span<const cr::Transform2> extra{};
    for (const PlaceSeed& seed : seeds) {
      if (seed.place == rec.id && seed.align) {
        seeds_[n] = seed.model_to_data;
        extra = seeds_.subspan(n, 1);
        break;
      }
    }
    if (extra.empty() && params_.identity_seed) extra = kIdentity;
    candidates_[n] = cr::CandidateModel{rec.id, database_.points(rec),
                                        cache.valid ? &cache.features : nullptr, extra};
    ++n;
  }
  if (n == 0) return false;
  auto res = cr::recognise_candidates(recogniser_, candidates_.first(n), outcomes_.first(n));
  if (!res) return std::unexpected(from(PlaceError::Step::recognition, res.error()));
  result = *res;
  d.candidates += res->candidates;
  gate_passes(n, seeds, d, result);
  // The closest candidate, for the report when none passes or nearly passes.
  for (std::size_t i = 0; i < n; ++i) {
    const cr::CandidateOutcome& o = outcomes_[i];
    if (!o.valid || !o.match.has_transform()) continue;
    if (d.closest == cm::kNoModel || o.match.model_fraction * o.match.data_fraction >
                                         d.closest_model_fraction * d.closest_data_fraction) {
      d.closest = o.id;
      d.closest_model_fraction = o.match.model_fraction;
      d.closest_data_fraction = o.match.data_fraction;
      d.closest_pose = o.match.robot_pose;
    }
  }
  return true;
}

namespace {

/// Passes before near misses; then more model, more data, lower index (as the database search).
bool contends_before(const cr::CandidateOutcome& a, std::uint32_t ia, const cr::CandidateOutcome& b,
                     std::uint32_t ib) noexcept {
  if (a.passed != b.passed) return a.passed;
  if (a.match.model_fraction != b.match.model_fraction) {
    return a.match.model_fraction > b.match.model_fraction;
  }
  if (a.match.data_fraction != b.match.data_fraction) {
    return a.match.data_fraction > b.match.data_fraction;
  }
  return ia < ib;
}

}  // namespace

void PlaceRecogniser::gate_passes(std::size_t n, std::span<const PlaceSeed> seeds, PlaceDecision& d,
                                  cr::DatabaseResult& result) noexcept {
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) {
    cr::CandidateOutcome& o = outcomes_[i];
    if (!o.valid || !o.passed) continue;
    for (const PlaceSeed& seed : seeds) {
      if (seed.place != candidates_[i].id) continue;
      if (seed.gate_ft > 0.0 || seed.gate_rad > 0.0) {
        const PoseDifference e =
            pose_difference(o.match.robot_pose, cr::robot_pose_in_model(seed.model_to_data));
        if ((seed.gate_ft > 0.0 && !(e.distance_ft <= seed.gate_ft)) ||
            (seed.gate_rad > 0.0 && !(e.angle_rad <= seed.gate_rad))) {
          o.passed = false;
          o.near_miss = false;
          ++d.refused;
          any = true;
        }
      }
      break;
    }
  }
  if (!any) return;
  // The verdict and the contenders again, from the outcomes (as recognise_candidates does).
  result.passed = 0;
  result.near_misses = 0;
  result.best = cr::DatabaseResult::kNone;
  result.contenders.reset();
  std::array<std::uint32_t, cr::kMaxContenders> top{};
  std::size_t n_top = 0;
  std::uint32_t contenders = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const cr::CandidateOutcome& o = outcomes_[i];
    if (!o.valid || !(o.passed || o.near_miss)) continue;
    result.passed += o.passed ? 1u : 0u;
    result.near_misses += o.near_miss ? 1u : 0u;
    ++contenders;
    const auto index = static_cast<std::uint32_t>(i);
    std::size_t at = n_top;
    while (at > 0 && contends_before(o, index, outcomes_[top[at - 1]], top[at - 1])) --at;
    if (at >= top.size()) continue;
    const std::size_t last = n_top < top.size() ? n_top : top.size() - 1;
    for (std::size_t k = last; k > at; --k) top[k] = top[k - 1];
    top[at] = index;
    if (n_top < top.size()) ++n_top;
  }
  for (std::size_t k = 0; k < n_top; ++k) result.contenders.push(top[k]);
  result.contenders.count_dropped(contenders - static_cast<std::uint32_t>(n_top));
  if (n_top > 0) {
    result.best = top[0];
    result.best_id = candidates_[top[0]].id;
    result.best_match = outcomes_[top[0]].match;
  }
  if (result.passed == 1) {
    result.verdict = cr::Verdict::recognised;
  } else if (result.passed >= 2 || result.near_misses > 0) {
    result.verdict = cr::Verdict::ambiguous;
  } else {
    result.verdict = cr::Verdict::new_location;
  }
}

std::optional<std::uint32_t> PlaceRecogniser::agreeing_contender(
    const cr::DatabaseResult& result, std::span<const PlaceSeed> seeds) const noexcept {
  std::optional<std::uint32_t> agreeing;
  std::uint32_t count = 0;
  for (const std::uint32_t i : result.contenders) {
    const cr::CandidateOutcome& o = outcomes_[i];
    if (!o.valid || !o.passed) continue;
    for (const PlaceSeed& seed : seeds) {
      if (seed.place != candidates_[i].id) continue;
      const PoseDifference e =
          pose_difference(o.match.robot_pose, cr::robot_pose_in_model(seed.model_to_data));
      if (e.distance_ft <= params_.prior_gate_ft && e.angle_rad <= params_.prior_gate_rad) {
        if (!agreeing) agreeing = i;  // contenders are in rank order: the first is the best
        ++count;
      }
      break;
    }
  }
  if (count == 1 || (count > 1 && params_.best_of_agreeing && count == result.passed)) {
    return agreeing;
  }
  return std::nullopt;
}

std::expected<PlaceDecision, PlaceError> PlaceRecogniser::process(
    std::span<const features::DataPoint> data, std::uint64_t stamp,
    std::span<const PlaceSeed> seeds) noexcept {
  PlaceDecision d;
  d.previous = current_.value_or(cm::kNoModel);
  cr::DatabaseResult result;
  result.verdict = cr::Verdict::new_location;
  if (data.empty()) return std::unexpected(from(PlaceError::Step::data, Error::empty_input));
  if (auto ok = recogniser_.set_data(data, params_.recognition); !ok) {
    return std::unexpected(from(PlaceError::Step::data, ok.error()));
  }
  // Ch. 6: the current place and its neighbours first; every model when lost or when none of
  // those passes.
  const bool have_near = current_.has_value();
  auto first = search(have_near, seeds, d, result);
  if (!first) return std::unexpected(first.error());
  const bool none_passed = result.verdict == cr::Verdict::new_location ||
                           (params_.widen_after_near_miss &&
                            result.verdict == cr::Verdict::ambiguous && result.passed == 0);
  if (have_near && params_.widen_when_unrecognised && none_passed) {
    d.widened = true;
    d.refused = 0;  // the second round tries every model again, the first round's among them
    auto second = search(false, seeds, d, result);
    if (!second) return std::unexpected(second.error());
  }
  // 10.1: the location estimate decides an ambiguous search when exactly one passing
  // contender's pose agrees with the caller's prediction (its seed) for that model.
  if (result.verdict == cr::Verdict::ambiguous && !seeds.empty()) {
    if (const auto i = agreeing_contender(result, seeds)) {
      result.verdict = cr::Verdict::recognised;
      result.best = *i;
      result.best_id = candidates_[*i].id;
      result.best_match = outcomes_[*i].match;
    }
  }
  d.passed = result.passed;
  d.near_misses = result.near_misses;
  for (std::uint32_t i : result.contenders) d.contenders.push(candidates_[i].id);
  if (result.best != cr::DatabaseResult::kNone) {
    d.match = result.best_match;
    d.place = candidates_[result.best].id;
    d.data_fraction = result.best_match.data_fraction;
    d.model_fraction = result.best_match.model_fraction;
  }

  switch (result.verdict) {
    case cr::Verdict::recognised: {
      d.verdict = PlaceVerdict::recognised;
      d.pose = result.best_match.robot_pose;
      const cm::ModelRecord* rec = database_.find(d.place);
      if (rec == nullptr)
        return std::unexpected(from(PlaceError::Step::database, Error::not_found));
      // App. B: the data in the model frame, the inverse of recognition's model-to-data map.
      const cr::Transform2 to_model = cr::inverse(result.best_match.model_to_data);
      data_in_model_.reset();
      for (std::size_t i = 0; i < data.size(); ++i) {
        if (!data_in_model_.push({})) {
          return std::unexpected(from(PlaceError::Step::update, Error::capacity_exceeded));
        }
      }
      if (auto ok = cm::transform_data_set(data, to_model, data_in_model_.items()); !ok) {
        return std::unexpected(from(PlaceError::Step::update, ok.error()));
      }
      updated_.reset();
      auto up = cm::update_model(database_.points(*rec), data_in_model_.items(), rec->grid_size_ft,
                                 params_.update, update_scratch_, updated_);
      if (!up) return std::unexpected(from(PlaceError::Step::update, up.error()));
      d.update = *up;
      if (auto ok = database_.replace(d.place, updated_.items(), stamp, 1); !ok) {
        return std::unexpected(from(PlaceError::Step::database, ok.error()));
      }
      current_ = d.place;
      break;
    }
    case cr::Verdict::new_location: {
      d.verdict = PlaceVerdict::new_place;
      updated_.reset();
      auto init = cm::initialize_model(data, params_.update, updated_);
      if (!init) return std::unexpected(from(PlaceError::Step::update, init.error()));
      d.update = *init;
      std::array<char, 24> buf{};
      auto id = database_.add(place_name(database_.next_id(), buf),
                              params_.recognition.grid_size_ft, updated_.items(), stamp);
      if (!id) return std::unexpected(from(PlaceError::Step::database, id.error()));
      d.place = *id;
      d.pose = {};
      current_ = *id;
      break;
    }
    case cr::Verdict::ambiguous:
      d.verdict = PlaceVerdict::ambiguous;
      if (params_.lost_after_ambiguous) current_.reset();
      break;
  }
  if (d.previous != cm::kNoModel && current_ && *current_ != d.previous) {
    (void)map_.record_traversal(d.previous, *current_, std::nullopt);
  }
  return d;
}

}  // namespace marvel::core::pipeline
