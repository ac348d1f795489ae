// Recognition of a data set against one model: alignments, refinement, transform and
// recognition tests (thesis 5, 6.1).
#include "marvel/core/recognition/recognise.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "detail.hpp"

namespace marvel::core::recognition {
namespace {

using detail::fail;

constexpr detail::FieldNames kDataNames{"data", "data.x_ft", "data.y_ft", "data.weight"};
constexpr detail::FieldNames kModelNames{"model", "model.x_ft", "model.y_ft", "model.weight"};
// Coordinates beyond this are not floor positions (and keep squared distances exact).
constexpr double kMaxCoordinateFt = 1.0e6;

// Checks `in` (data weights are in (0, 1], 4.4; model weights positive, 7) and copies it into
// `staging` as plane points.
template <class In>
RecognitionResult<std::span<const PlanePoint>> stage(std::span<const In> in,
                                                     std::span<PlanePoint> staging,
                                                     std::size_t capacity,
                                                     const detail::FieldNames& names,
                                                     double max_weight) noexcept {
  if (in.empty()) return fail(Error::empty_input, names.set);
  if (in.size() > capacity || in.size() > staging.size()) {
    return fail(Error::capacity_exceeded, names.set, static_cast<std::uint32_t>(in.size()));
  }
  if (auto ok = detail::check_points(in, names, max_weight, kMaxCoordinateFt); !ok) {
    return std::unexpected(ok.error());
  }
  for (std::size_t i = 0; i < in.size(); ++i) {
    staging[i] = {in[i].x_ft, in[i].y_ft, in[i].weight, static_cast<std::uint32_t>(i)};
  }
  return std::span<const PlanePoint>(staging.first(in.size()));
}

// Cells of the indexes: the largest radius a query uses.
double index_cell_ft(const RecognitionParams& p) noexcept {
  return std::max(search_radius_ft(p, 0), recognition_radius_ft(p));
}

// Cells of the data index's radius tables: the smallest radius a query uses.
double table_cell_ft(const RecognitionParams& p) noexcept {
  return std::min(search_radius_ft(p, p.search_radius_count - 1), recognition_radius_ft(p));
}

}  // namespace

std::string_view to_string(MatchOutcome outcome) noexcept {
  switch (outcome) {
    case MatchOutcome::recognised: return "recognised";
    case MatchOutcome::not_recognised: return "not_recognised";
    case MatchOutcome::no_alignment: return "no_alignment";
    case MatchOutcome::all_rejected: return "all_rejected";
  }
  return "unknown";
}

bool better(const AlignmentScore& a, const AlignmentScore& b) noexcept {
  if (a.matched_weight != b.matched_weight) return a.matched_weight > b.matched_weight;
  if (a.variance_ft2 != b.variance_ft2) return a.variance_ft2 < b.variance_ft2;
  if (a.matched_data != b.matched_data) return a.matched_data > b.matched_data;
  return a.order < b.order;
}

bool passes_recognition_test(double data_fraction, double model_fraction,
                             const RecognitionParams& params) noexcept {
  return data_fraction >= params.min_data_fraction && model_fraction >= params.min_model_fraction;
}

bool is_near_miss(double data_fraction, double model_fraction,
                  const RecognitionParams& params) noexcept {
  return params.near_miss_margin > 0.0 &&
         !passes_recognition_test(data_fraction, model_fraction, params) &&
         data_fraction >= params.min_data_fraction - params.near_miss_margin &&
         model_fraction >= params.min_model_fraction - params.near_miss_margin;
}

RecognitionResult<void> Recogniser::set_data(std::span<const features::DataPoint> data,
                                             const RecognitionParams& params) noexcept {
  has_data_ = false;
  if (const RecognitionResult<void> ok = validate(params); !ok) return ok;
  if (scratch_.data_cells.size() < kIndexCellEntries) {
    return fail(Error::invalid_argument, "scratch.data_cells");
  }
  if (scratch_.model_cells.size() < kIndexCellEntries) {
    return fail(Error::invalid_argument, "scratch.model_cells");
  }
  if (scratch_.hough.buckets.size() < kHoughBuckets ||
      scratch_.hough.touched.size() < kHoughBuckets) {
    return fail(Error::invalid_argument, "scratch.hough");
  }
  if (scratch_.alignment_candidates.empty()) {
    return fail(Error::invalid_argument, "scratch.alignment_candidates");
  }
  const auto staged = stage(data, scratch_.staging, scratch_.data_points.size(), kDataNames, 1.0);
  if (!staged) return std::unexpected(staged.error());
  params_ = params;
  if (!data_index_.build(*staged, index_cell_ft(params_), scratch_.data_cells,
                         scratch_.data_points)) {
    return fail(Error::invalid_argument, "data");
  }
  if (!compute_features(data_index_.points(), params_, scratch_.hough, data_features_)) {
    return fail(Error::invalid_argument, "params");
  }
  // Candidate tables for the radii the refinement and the transform test query the data at.
  std::array<double, kMaxSearchRadii + 1> radii{};
  const std::uint32_t n_radii =
      std::min<std::uint32_t>(params_.search_radius_count, kMaxSearchRadii);
  for (std::uint32_t k = 0; k < n_radii; ++k) radii[k] = search_radius_ft(params_, k);
  radii[n_radii] = recognition_radius_ft(params_);
  (void)data_index_.add_radius_tables(std::span<const double>(radii.data(), n_radii + 1),
                                      table_cell_ft(params_), scratch_.radius_tables);
  has_data_ = true;
  return {};
}

RecognitionResult<void> Recogniser::index_model(std::span<const model::ModelPoint> model) noexcept {
  if (!has_data_) return fail(Error::not_found, "data");
  const double max_weight = std::numeric_limits<double>::max();
  const auto staged =
      stage(model, scratch_.staging, scratch_.model_points.size(), kModelNames, max_weight);
  if (!staged) return std::unexpected(staged.error());
  if (!model_index_.build(*staged, index_cell_ft(params_), scratch_.model_cells,
                          scratch_.model_points)) {
    return fail(Error::invalid_argument, "model");
  }
  return {};
}

RecognitionResult<void> Recogniser::compute_model_features(std::span<const model::ModelPoint> model,
                                                           SetFeatures& out) noexcept {
  if (const RecognitionResult<void> ok = index_model(model); !ok) return ok;
  if (!compute_features(model_index_.points(), params_, scratch_.hough, out)) {
    return fail(Error::invalid_argument, "params");
  }
  return {};
}

RecognitionResult<ModelMatch> Recogniser::match(std::span<const model::ModelPoint> model,
                                                const SetFeatures* cached,
                                                std::span<const Transform2> seeds) noexcept {
  if (const RecognitionResult<void> ok = index_model(model); !ok) {
    return std::unexpected(ok.error());
  }
  ModelMatch result;
  RecognitionStats& stats = result.stats;
  const std::span<const PlanePoint> model_points = model_index_.points();
  const std::span<const PlanePoint> data_points = data_index_.points();
  const SetFeatures* features = cached;
  if (features == nullptr) {
    if (!compute_features(model_points, params_, scratch_.hough, model_features_)) {
      return fail(Error::invalid_argument, "params");
    }
    features = &model_features_;
    stats.model_hough = model_features_.hough;
  }
  stats.model_lines = static_cast<std::uint32_t>(features->lines.size());
  stats.model_corners = static_cast<std::uint32_t>(features->corners.size());
  double model_weight = 0.0;
  for (const PlanePoint& m : model_points) model_weight += m.weight;
  result.model_weight = model_weight;
  result.model_points = static_cast<std::uint32_t>(model_points.size());
  result.data_points = static_cast<std::uint32_t>(data_points.size());

  alignments_.reset();
  if (params_.line_alignments) {
    stats.alignments = initial_alignments(data_features_, *features, params_,
                                          scratch_.alignment_candidates, alignments_);
  }
  const std::size_t n_seeds = std::min(seeds.size(), kMaxSeedAlignments);
  stats.seeds = static_cast<std::uint32_t>(n_seeds);
  stats.seeds_dropped = static_cast<std::uint32_t>(seeds.size() - n_seeds);
  const std::size_t n_alignments = alignments_.size() + n_seeds;

  const double rec_radius = recognition_radius_ft(params_);
  bool have_best = false;
  AlignmentScore best{};
  // The matched data points only break ties of weight and S^2 (better()), so they are counted
  // for such a tie and for the winner, not for every alignment.
  bool best_data_counted = false;
  const auto count_data = [&](const Transform2& t) {
    return count_matched_data(data_points, model_index_, t, rec_radius);
  };
  Transform2 best_transform{};
  MatchSums best_sums{};
  for (std::size_t k = 0; k < n_alignments; ++k) {
    const Transform2 initial =
        k < alignments_.size() ? alignments_[k].model_to_data : seeds[k - alignments_.size()];
    const Refinement refined = refine_alignment(model_points, model_weight, data_index_, initial,
                                                params_, scratch_.refine_hits);
    if (refined.rejected_early) {
      ++stats.rejected_early;
      continue;
    }
    ++stats.refined;
    stats.updates += refined.updates;
    for (std::uint32_t p = 0; p < refined.pass_count; ++p) {
      ++stats.stops[static_cast<std::size_t>(refined.passes[p].stop)];
    }
    const RadiusPass& last = refined.passes[refined.pass_count - 1];
    const MatchSums sums =
        last.radius_ft == rec_radius
            ? last.sums
            : match_model(model_points, data_index_, refined.model_to_data, rec_radius);
    AlignmentScore score{sums.matched_weight, sums.variance_ft2(), 0,
                         static_cast<std::uint32_t>(k)};
    const bool tie = have_best && score.matched_weight == best.matched_weight &&
                     score.variance_ft2 == best.variance_ft2;
    if (tie) {
      if (!best_data_counted) best.matched_data = count_data(best_transform);
      best_data_counted = true;
      score.matched_data = count_data(refined.model_to_data);
    }
    if (!have_best || better(score, best)) {
      best_data_counted = tie;
      have_best = true;
      best = score;
      best_transform = refined.model_to_data;
      best_sums = sums;
    }
  }
  if (!have_best) {
    result.outcome = n_alignments == 0 ? MatchOutcome::no_alignment : MatchOutcome::all_rejected;
    return result;
  }
  if (!best_data_counted) best.matched_data = count_data(best_transform);
  result.model_to_data = best_transform;
  result.robot_pose = robot_pose_in_model(best_transform);
  result.matched_model_weight = best_sums.matched_weight;
  result.matched_model_points = best_sums.matched;
  result.model_fraction = model_weight > 0.0 ? best_sums.matched_weight / model_weight : 0.0;
  result.matched_data = best.matched_data;
  result.data_fraction =
      static_cast<double>(best.matched_data) / static_cast<double>(data_points.size());
  result.variance_ft2 = best.variance_ft2;
  result.best_alignment = best.order;
  result.outcome = passes_recognition_test(result.data_fraction, result.model_fraction, params_)
                       ? MatchOutcome::recognised
                       : MatchOutcome::not_recognised;
  return result;
}

}  // namespace marvel::core::recognition
