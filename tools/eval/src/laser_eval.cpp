// The online loop over real laser logs (see laser_eval.hpp).
#include "laser_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <unordered_map>

#include "marvel/core/arena.hpp"
#include "marvel/core/recognition/database.hpp"

namespace marvel::eval {

namespace {

using Arena = core::CoreArena<core::profiles::thesis_288x227>;
constexpr double kMPerFt = 0.3048;

/// A point in the world of the log, in feet (the world scaled, so that grid distances apply).
using WorldPoint = core::Point2;

/// Points hashed into square cells of side `r` for "is any point within r" queries.
class PointHash {
 public:
  explicit PointHash(double r) : r_(r) {}
  void add(WorldPoint p) { cells_[key(cell(p.x_ft), cell(p.y_ft))].push_back(p); }
  /// Whether a point lies within `radius` (at most the hash's r) of p.
  [[nodiscard]] bool near(WorldPoint p) const { return near(p, r_); }
  [[nodiscard]] bool near(WorldPoint p, double radius) const {
    const long cx = cell(p.x_ft), cy = cell(p.y_ft);
    for (long dx = -1; dx <= 1; ++dx) {
      for (long dy = -1; dy <= 1; ++dy) {
        auto it = cells_.find(key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (const WorldPoint& q : it->second) {
          if (std::hypot(q.x_ft - p.x_ft, q.y_ft - p.y_ft) <= radius) return true;
        }
      }
    }
    return false;
  }

 private:
  [[nodiscard]] long cell(double v) const { return static_cast<long>(std::floor(v / r_)); }
  static std::uint64_t key(long x, long y) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) |
           static_cast<std::uint32_t>(y);
  }
  double r_;
  std::unordered_map<std::uint64_t, std::vector<WorldPoint>> cells_;
};

/// 10.2 for data points that keep their measured positions: the second set taken into the
/// first's frame, one point per grid square of the first frame, the first set's point where
/// both have one (recognition::combine_data_sets puts every point at its square's centre).
/// Sorted by square (deterministic).
std::vector<core::features::DataPoint> combine_keeping_positions(
    const std::vector<core::features::DataPoint>& first,
    const std::vector<core::features::DataPoint>& second, const core::Transform2& second_to_first,
    double g) {
  std::map<std::pair<long, long>, core::features::DataPoint> squares;
  const auto key = [g](double x, double y) {
    return std::pair<long, long>{static_cast<long>(std::floor(x / g)),
                                 static_cast<long>(std::floor(y / g))};
  };
  for (const auto& p : first) squares.emplace(key(p.x_ft, p.y_ft), p);
  for (const auto& p : second) {
    const core::Point2 q = core::apply(second_to_first, {p.x_ft, p.y_ft});
    squares.emplace(key(q.x_ft, q.y_ft),
                    core::features::DataPoint{.x_ft = q.x_ft, .y_ft = q.y_ft, .weight = p.weight});
  }
  std::vector<core::features::DataPoint> out;
  out.reserve(squares.size());
  for (const auto& [k, p] : squares) out.push_back(p);
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// A pose difference in metres and degrees (the report's units).
void to_m_deg(const core::PoseDifference& e, double& m, double& deg) noexcept {
  m = e.distance_ft * kMPerFt;
  deg = e.angle_rad * 180.0 / std::numbers::pi;
}

}  // namespace

const char* to_string(LaserOutcome outcome) noexcept {
  switch (outcome) {
    case LaserOutcome::correct_recognition: return "correct recognition";
    case LaserOutcome::false_positive: return "false positive";
    case LaserOutcome::wrong_pose: return "wrong pose";
    case LaserOutcome::false_negative: return "false negative";
    case LaserOutcome::correct_new: return "correct new place";
    case LaserOutcome::ambiguous: return "ambiguous";
  }
  return "?";
}

LaserOutcome score_recognition(double overlap, const core::PoseDifference& error,
                               const LaserScoring& scoring) noexcept {
  if (!(overlap >= scoring.correct_overlap)) return LaserOutcome::false_positive;
  const double heading_deg = error.angle_rad * 180.0 / std::numbers::pi;
  if (!(error.distance_ft * kMPerFt <= scoring.wrong_pose_position_m) ||
      !(heading_deg <= scoring.wrong_pose_heading_deg)) {
    return LaserOutcome::wrong_pose;
  }
  return LaserOutcome::correct_recognition;
}

std::expected<LaserRun, std::string> run_laser_log(const std::string& log_name,
                                                   const std::vector<LaserDataSet>& sets,
                                                   LaserMethod method, const LaserScoring& scoring,
                                                   double grid_size_ft,
                                                   const LaserLoopParams& loop) {
  auto arena = std::make_unique<Arena>();
  core::pipeline::PlaceParams params;
  params.recognition.grid_size_ft = grid_size_ft;
  params.update.match_distance_squares = 1.0;
  if (method == LaserMethod::marvel) {
    // Real-data settings (measured on intel, aces, csail and freiburg-079; the recognition test
    // and its thresholds stay the thesis' own). A laser data set has many more accidental
    // corners than a stereo one, so the thesis' top ten lines, line pairs and alignments often
    // miss the right alignment: 16 lines and line pairs, 40 alignments after skipping
    // near-copies (within 1 square and 5 deg of a better-ranked one). delta_1 (thesis: stop when
    // S^2 < 1 ft^2) stops refinement before it has pulled a 0.4-0.7 data fraction up to the
    // recognition test's 0.8 on these scans; 0.1 ft^2 lets it converge.
    params.recognition.top_lines = 16;
    params.recognition.top_line_pairs = 16;
    params.recognition.top_alignments = 40;
    params.recognition.duplicate_alignment_squares = 1.0;
    params.recognition.duplicate_alignment_deg = 5.0;
    params.recognition.variance_small_squares2 = 0.1;
  }
  if (method == LaserMethod::baseline) {
    params.recognition.line_alignments = false;
    params.identity_seed = true;
  }
  params.lost_after_ambiguous = loop.lost_after_ambiguous;
  params.widen_after_near_miss = loop.widen_after_near_miss;
  params.best_of_agreeing = loop.best_of_agreeing;
  core::pipeline::PlaceRecogniser places(*arena, params);

  LaserRun run;
  run.log = log_name;
  run.method = method;
  // Per model: its frame's true pose (the data set that created it) and its points placed in
  // the world with it, hashed; rebuilt only when the model changes (a new version after an
  // update), not for every data set.
  struct ModelInWorld {
    WorldPose frame;
    std::uint64_t updated_stamp = 0;
    std::uint32_t data_sets = 0;
    bool built = false;
    std::vector<WorldPoint> points;
    std::vector<double> weights;
    double total_weight = 0.0;
    PointHash hash{1.0};
  };
  std::unordered_map<std::uint32_t, ModelInWorld> models;
  const double r_ft = scoring.match_squares * grid_size_ft;
  const double test_ft =
      std::min(r_ft, params.recognition.recognition_radius_squares * grid_size_ft);
  std::vector<double> pos_errors, head_errors;
  std::size_t points = 0;
  std::size_t recognised_revisits = 0;
  std::size_t recognised_loose = 0;
  std::size_t recognised_strict = 0;
  const auto t0 = std::chrono::steady_clock::now();
  core::Transform2 estimate{};
  std::unordered_map<std::uint32_t, core::Transform2> frame_estimate;
  // The location estimate's uncertainty (for the gate). Every frame was placed by the estimate
  // when it was created, and the estimate is re-anchored at a frame when that model is
  // recognised: the frames form a tree (a model's parent is the frame the estimate was anchored
  // at when the model was created, the edge the odometry travelled since), and the error
  // between the estimate's prediction in a model and the truth is the odometry noise along the
  // tree path from the model's frame to the estimate. A path holds the steps' sum of lengths and
  // of squared lengths.
  struct Path {
    double sum_m = 0.0;
    double sum_m2 = 0.0;
  };
  struct FrameNode {
    std::optional<std::uint32_t> parent;
    Path edge;
    std::uint32_t depth = 0;
  };
  std::unordered_map<std::uint32_t, FrameNode> tree;
  std::optional<std::uint32_t> anchor;  // the frame the estimate was last placed from
  Path since_anchor;
  const auto path_to_estimate = [&](std::uint32_t id) {
    Path p = since_anchor;
    if (!anchor) {  // no frame yet: the model's chain back to the root, then the estimate's
      for (std::optional<std::uint32_t> m = id; m; m = tree[*m].parent) {
        p.sum_m += tree[*m].edge.sum_m;
        p.sum_m2 += tree[*m].edge.sum_m2;
      }
      return p;
    }
    std::uint32_t a = id, b = *anchor;
    while (a != b) {
      const bool up_a = tree[a].depth >= tree[b].depth;
      std::uint32_t& m = up_a ? a : b;
      p.sum_m += tree[m].edge.sum_m;
      p.sum_m2 += tree[m].edge.sum_m2;
      if (!tree[m].parent) {  // different roots (should not happen: one estimate)
        p.sum_m = std::numeric_limits<double>::infinity();
        return p;
      }
      m = *tree[m].parent;
    }
    return p;
  };
  struct Gate {
    double ft = 0.0;
    double rad = 0.0;
  };
  // Per step of length d: translation noise f d per axis, heading noise h d (random walk); along
  // a path of total length L the heading error displaces the end by about sigma_theta L / sqrt(3)
  // (the integral of a random walk).
  const auto gate_of = [&](std::uint32_t id) {
    const Path p = path_to_estimate(id);
    const double f = loop.odometry_noise_fraction;
    const double h = loop.odometry_noise_deg_per_m * std::numbers::pi / 180;
    const double sd_xy_m = f * std::sqrt(p.sum_m2);
    const double sd_rad = h * std::sqrt(p.sum_m2);
    const double lever_m = sd_rad * p.sum_m / std::sqrt(3.0);
    const double k = loop.gate_sigmas;
    return Gate{
        (loop.gate_floor_m + k * std::sqrt(2 * sd_xy_m * sd_xy_m + lever_m * lever_m)) / kMPerFt,
        loop.gate_floor_deg * std::numbers::pi / 180 + k * sd_rad};
  };
  std::optional<core::Transform2> previous_frame;
  std::mt19937 rng(loop.noise_seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  // 10.2: an ambiguous data set is kept and combined with the next one (the odometry between
  // them) for a second recognition attempt.
  std::vector<core::features::DataPoint> pending;
  std::vector<core::features::DataPoint> combine_storage(4096);
  LaserDataSet combined_set;
  for (const LaserDataSet& d_in : sets) {
    if (d_in.points.empty()) continue;
    core::Transform2 step{};
    {
      const core::Transform2 f = marvel_frame_in_world(d_in.pose);
      if (previous_frame) {
        core::Transform2 rel = core::compose(core::inverse(*previous_frame), f);
        const double dist_m = std::hypot(rel.x_ft, rel.y_ft) * kMPerFt;
        const double sigma_ft = loop.odometry_noise_fraction * dist_m / kMPerFt;
        rel.x_ft += sigma_ft * unit(rng);
        rel.y_ft += sigma_ft * unit(rng);
        rel.theta_rad +=
            loop.odometry_noise_deg_per_m * dist_m * std::numbers::pi / 180 * unit(rng);
        estimate = core::compose(estimate, rel);
        step = rel;
        since_anchor.sum_m += dist_m;
        since_anchor.sum_m2 += dist_m * dist_m;
      }
      previous_frame = f;
    }
    bool combined = false;
    if (loop.combine_ambiguous && !pending.empty()) {
      combined_set = d_in;
      if (loop.combine_keeps_positions) {
        combined_set.points =
            combine_keeping_positions(d_in.points, pending, core::inverse(step), grid_size_ft);
        combined = true;
      } else {
        core::Bounded<core::features::DataPoint> out{
            std::span<core::features::DataPoint>(combine_storage)};
        auto c = core::recognition::combine_data_sets(d_in.points, pending, core::inverse(step),
                                                      grid_size_ft, out);
        if (c) {
          combined_set.points.assign(out.items().begin(), out.items().end());
          combined = true;
        }
      }
    }
    pending.clear();
    const LaserDataSet& d = combined ? combined_set : d_in;
    // One pass over the models' frames: the robot's predicted pose in each. Models within the
    // radius get it as a seed (10.1); when lost (after an ambiguous decision) the nearest names
    // the current place (Ch. 6: its neighbours first).
    const bool locate = loop.locate_when_lost && !places.current_place();
    double best_ft = loop.locate_radius_m / kMPerFt;
    std::optional<core::model::ModelId> nearest;
    std::vector<core::pipeline::PlaceSeed> seeds;
    for (const auto& [id, frame] : frame_estimate) {
      const core::Transform2 in_model = core::compose(core::inverse(frame), estimate);
      const double dist_ft = std::hypot(in_model.x_ft, in_model.y_ft);
      const bool near_frame = dist_ft * kMPerFt <= loop.locate_radius_m;
      const bool gated = loop.gate_sigmas > 0.0;
      if (method == LaserMethod::marvel && (near_frame || gated)) {
        const Gate g = gated ? gate_of(id) : Gate{};
        seeds.push_back({.place = id,
                         .model_to_data = core::inverse(in_model),
                         .align = near_frame,
                         .gate_ft = g.ft,
                         .gate_rad = g.rad});
      }
      if (locate && (dist_ft < best_ft || (dist_ft == best_ft && nearest && id < *nearest))) {
        best_ft = dist_ft;
        nearest = id;
      }
    }
    if (nearest) places.set_current_place(nearest);
    points += d.points.size();
    // Truth: the data set's own points in the world (not a combination's), and their overlap
    // with every model now.
    const core::Transform2 data_frame = marvel_frame_in_world(d_in.pose);
    std::vector<WorldPoint> world;
    world.reserve(d_in.points.size());
    for (const auto& p : d_in.points) world.push_back(core::apply(data_frame, {p.x_ft, p.y_ft}));
    PointHash data_hash(r_ft);
    for (const WorldPoint& w : world) data_hash.add(w);
    // Overlap at the true poses: the data-side fraction (data points with a model point near)
    // and the model-side weighted fraction (model weight with a data point near), within the
    // scoring's radius and within the recognition test's own radius.
    struct Overlap {
      double data = 0.0;
      double model = 0.0;
      double data_at_test = 0.0;
      double model_at_test = 0.0;
    };
    auto overlap_with = [&](const core::model::ModelRecord& rec) {
      ModelInWorld& m = models.at(rec.id);
      if (!m.built || m.updated_stamp != rec.updated_stamp || m.data_sets != rec.data_sets) {
        const core::Transform2 frame = marvel_frame_in_world(m.frame);
        m.points.clear();
        m.weights.clear();
        m.total_weight = 0.0;
        m.hash = PointHash(r_ft);
        for (const auto& q : places.database().points(rec)) {
          m.points.push_back(core::apply(frame, {q.x_ft, q.y_ft}));
          m.weights.push_back(q.weight);
          m.total_weight += q.weight;
          m.hash.add(m.points.back());
        }
        m.updated_stamp = rec.updated_stamp;
        m.data_sets = rec.data_sets;
        m.built = true;
      }
      double matched_weight = 0.0, matched_weight_test = 0.0;
      for (std::size_t i = 0; i < m.points.size(); ++i) {
        matched_weight += data_hash.near(m.points[i]) ? m.weights[i] : 0.0;
        matched_weight_test += data_hash.near(m.points[i], test_ft) ? m.weights[i] : 0.0;
      }
      std::size_t hit = 0, hit_test = 0;
      for (const WorldPoint& w : world) {
        hit += m.hash.near(w) ? 1 : 0;
        hit_test += m.hash.near(w, test_ft) ? 1 : 0;
      }
      const double n = static_cast<double>(world.size());
      const double tw = m.total_weight;
      return Overlap{static_cast<double>(hit) / n, tw > 0.0 ? matched_weight / tw : 0.0,
                     static_cast<double>(hit_test) / n, tw > 0.0 ? matched_weight_test / tw : 0.0};
    };
    LaserDecision ld;
    // A pose in model `id` against the location estimate's prediction there, and the gate's
    // limits for that model; false when the estimate has not placed that model.
    const auto against_prior = [&](std::uint32_t id, const core::Transform2& pose, double& m,
                                   double& deg) {
      if (!frame_estimate.count(id)) return false;
      to_m_deg(
          core::pose_difference(pose, core::compose(core::inverse(frame_estimate[id]), estimate)),
          m, deg);
      if (loop.gate_sigmas > 0.0) {
        const Gate g = gate_of(id);
        ld.gate_m = g.ft * kMPerFt;
        ld.gate_deg = g.rad * 180.0 / std::numbers::pi;
      }
      return true;
    };
    ld.data_set = d.index;
    std::unordered_map<std::uint32_t, Overlap> overlap;  // before this data set's update
    bool revisit = false;
    for (const auto& rec : places.database().models()) {
      const Overlap o = overlap_with(rec);
      overlap[rec.id] = o;
      ld.best_overlap = std::max(ld.best_overlap, o.data);
      ld.loose_revisit = ld.loose_revisit || o.data >= scoring.loose_revisit_overlap;
      // A true revisit: the recognition test would pass at the true transform.
      revisit = revisit || (o.data >= params.recognition.min_data_fraction &&
                            o.model >= params.recognition.min_model_fraction);
      ld.revisit_at_test_radius =
          ld.revisit_at_test_radius || (o.data_at_test >= params.recognition.min_data_fraction &&
                                        o.model_at_test >= params.recognition.min_model_fraction);
    }
    auto decided = places.process(d.points, static_cast<std::uint64_t>(d.index) + 1, seeds);
    if (!decided) {
      const auto& e = decided.error();
      return std::unexpected(log_name + ": data set " + std::to_string(d.index) + ": " +
                             std::string(core::pipeline::to_string(e.step)) + ": " +
                             std::string(e.where) + ": " + std::string(core::to_string(e.code)));
    }
    const core::pipeline::PlaceDecision& pd = *decided;
    ld.verdict = pd.verdict;
    ld.place = pd.place;
    ld.candidates = pd.candidates;
    ld.passed = pd.passed;
    ld.refused = pd.refused;
    ld.near_misses = pd.near_misses;
    ld.combined = combined;
    ld.data_fraction = pd.data_fraction;
    ld.model_fraction = pd.model_fraction;
    if (pd.place == core::model::kNoModel ||
        pd.verdict == core::pipeline::PlaceVerdict::new_place) {
      ld.data_fraction = pd.closest_data_fraction;
      ld.model_fraction = pd.closest_model_fraction;
    }
    if (pd.verdict != core::pipeline::PlaceVerdict::recognised &&
        pd.closest != core::model::kNoModel && models.count(pd.closest)) {
      ld.closest = pd.closest;
      ld.closest_overlap = overlap.count(pd.closest) ? overlap[pd.closest].data : 0.0;
      to_m_deg(core::pose_difference(pd.closest_pose,
                                     true_transform(d.pose, models.at(pd.closest).frame)),
               ld.closest_error_m, ld.closest_error_deg);
      (void)against_prior(pd.closest, pd.closest_pose, ld.closest_prior_m, ld.closest_prior_deg);
    }
    switch (pd.verdict) {
      case core::pipeline::PlaceVerdict::recognised: {
        if (against_prior(pd.place, pd.pose, ld.prior_distance_m, ld.prior_heading_deg)) {
          estimate = core::compose(frame_estimate[pd.place], pd.pose);
          anchor = pd.place;
          since_anchor = {};
        }
        ld.chosen_overlap = overlap.count(pd.place) ? overlap[pd.place].data : 0.0;
        const core::PoseDifference e =
            core::pose_difference(pd.pose, true_transform(d.pose, models.at(pd.place).frame));
        to_m_deg(e, ld.position_error_m, ld.heading_error_deg);
        ld.outcome = score_recognition(ld.chosen_overlap, e, scoring);
        if (ld.outcome == LaserOutcome::false_positive) {
          ++run.summary.false_positives;
        } else if (ld.outcome == LaserOutcome::wrong_pose) {
          ++run.summary.wrong_poses;
        } else {
          ++run.summary.correct_recognitions;
          pos_errors.push_back(ld.position_error_m);
          head_errors.push_back(ld.heading_error_deg);
        }
        break;
      }
      case core::pipeline::PlaceVerdict::new_place:
        models[pd.place].frame = d.pose;
        frame_estimate[pd.place] = estimate;
        {
          FrameNode node{anchor, since_anchor, anchor ? tree[*anchor].depth + 1 : 0};
          tree[pd.place] = node;
        }
        anchor = pd.place;
        since_anchor = {};
        ld.outcome = revisit ? LaserOutcome::false_negative : LaserOutcome::correct_new;
        ++(revisit ? run.summary.false_negatives : run.summary.correct_new);
        break;
      case core::pipeline::PlaceVerdict::ambiguous:
        if (!combined) pending = d_in.points;
        ld.outcome = LaserOutcome::ambiguous;
        if (pd.place != core::model::kNoModel && overlap.count(pd.place)) {
          // The best contender, for the diagnosis (not scored).
          ld.chosen_overlap = overlap[pd.place].data;
          const core::PoseDifference e = core::pose_difference(
              pd.match.robot_pose, true_transform(d.pose, models.at(pd.place).frame));
          to_m_deg(e, ld.position_error_m, ld.heading_error_deg);
        }
        ++run.summary.ambiguous;
        break;
    }
    ld.true_revisit = revisit;
    const bool right_place =
        ld.outcome == LaserOutcome::correct_recognition || ld.outcome == LaserOutcome::wrong_pose;
    if (revisit) {
      ++run.summary.true_revisits;
      if (ld.outcome == LaserOutcome::correct_recognition) ++recognised_revisits;
      if (right_place) ++run.summary.right_place_revisits;
    }
    if (ld.loose_revisit) {
      ++run.summary.loose_revisits;
      if (ld.outcome == LaserOutcome::correct_recognition) ++recognised_loose;
    }
    if (ld.revisit_at_test_radius) {
      ++run.summary.strict_revisits;
      if (ld.outcome == LaserOutcome::correct_recognition) ++recognised_strict;
    }
    run.decisions.push_back(ld);
  }
  run.summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.summary.models = places.database().size();
  run.summary.data_sets = run.decisions.size();
  run.summary.mean_points = run.decisions.empty() ? 0.0
                                                  : static_cast<double>(points) /
                                                        static_cast<double>(run.decisions.size());
  run.summary.revisit_recall = run.summary.true_revisits == 0
                                   ? 0.0
                                   : static_cast<double>(recognised_revisits) /
                                         static_cast<double>(run.summary.true_revisits);
  run.summary.right_place_recall = run.summary.true_revisits == 0
                                       ? 0.0
                                       : static_cast<double>(run.summary.right_place_revisits) /
                                             static_cast<double>(run.summary.true_revisits);
  run.summary.loose_recall =
      run.summary.loose_revisits == 0
          ? 0.0
          : static_cast<double>(recognised_loose) / static_cast<double>(run.summary.loose_revisits);
  run.summary.strict_recall = run.summary.strict_revisits == 0
                                  ? 0.0
                                  : static_cast<double>(recognised_strict) /
                                        static_cast<double>(run.summary.strict_revisits);
  run.summary.median_position_error_m = median(pos_errors);
  run.summary.median_heading_error_deg = median(head_errors);
  for (double e : pos_errors)
    run.summary.max_position_error_m = std::max(run.summary.max_position_error_m, e);
  for (double e : head_errors)
    run.summary.max_heading_error_deg = std::max(run.summary.max_heading_error_deg, e);
  return run;
}

}  // namespace marvel::eval
