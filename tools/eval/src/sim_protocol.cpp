// The thesis' evaluation protocol (Ch. 8) on the simulated tour. See sim_protocol.hpp.
#include "sim_protocol.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <string_view>
#include <system_error>

#include "marvel/core/arena.hpp"
#include "marvel/core/capacity.hpp"
#include "marvel/core/model/transform.hpp"
#include "marvel/core/pipeline/data_set_builder.hpp"
#include "marvel/core/pipeline/place_recognition.hpp"
#include "marvel/core/recognition/params.hpp"
#include "marvel/core/recognition/recognise.hpp"
#include "marvel/imageio/read.hpp"
#include "marvel/sim/sequence/sequence_reader.hpp"
#include "marvel/sim/world/scene.hpp"

namespace marvel::eval {
namespace {

using Arena = core::CoreArena<core::profiles::thesis_288x227>;
using core::features::DataPoint;
using core::model::ModelPoint;
constexpr double kFeetPerMetre = 1.0 / 0.3048;
constexpr double kThesisModelFraction = 0.5;
constexpr double kThesisDataFraction = 0.8;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string core_error(std::string_view what, core::Error e) {
  return std::string(what) + ": " + std::string(core::to_string(e));
}

std::string recognition_error(std::string_view what, const core::recognition::RecognitionError& e) {
  std::string s =
      std::string(what) + ": " + std::string(core::to_string(e.code)) + " (" + std::string(e.where);
  if (e.index != core::recognition::RecognitionError::kNoIndex) {
    s += " #" + std::to_string(e.index);
  }
  return s + ")";
}

/// "visit-07" -> 7; 0 for any other name.
int visit_number(const std::string& name) {
  constexpr std::string_view kPrefix = "visit-";
  if (name.size() <= kPrefix.size() || name.compare(0, kPrefix.size(), kPrefix) != 0) return 0;
  int n = 0;
  for (std::size_t i = kPrefix.size(); i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9' || n > 10000) return 0;
    n = n * 10 + (name[i] - '0');
  }
  return n;
}

/// Reads every visit of the tour and turns its images into vertical edges (the data set before
/// the floor grid). Visits in (room directory, visit number) order.
std::expected<std::vector<SimVisit>, std::string> load_visits(const SimProtocolOptions& options,
                                                              Arena& arena,
                                                              core::StereoRig& rig_out,
                                                              const SimProgress& progress) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(options.tour_dir, ec)) {
    return std::unexpected(options.tour_dir.string() + ": not a directory (the tour)");
  }
  std::vector<fs::path> rooms;
  for (const auto& entry : fs::directory_iterator(options.tour_dir, ec)) {
    if (entry.is_directory()) rooms.push_back(entry.path());
  }
  if (ec) return std::unexpected(options.tour_dir.string() + ": " + ec.message());
  std::sort(rooms.begin(), rooms.end());

  std::vector<SimVisit> visits;
  bool have_rig = false;
  for (const auto& room_dir : rooms) {
    std::vector<std::pair<int, fs::path>> dirs;
    for (const auto& entry : fs::directory_iterator(room_dir, ec)) {
      const int n = visit_number(entry.path().filename().string());
      if (entry.is_directory() && n > 0) dirs.emplace_back(n, entry.path());
    }
    std::sort(dirs.begin(), dirs.end());
    for (const auto& [number, dir] : dirs) {
      if (progress) progress("data set " + dir.string());
      auto seq = sim::read_sequence(dir, sim::ReadSequenceOptions{.check_image_headers = false});
      if (!seq) return std::unexpected(seq.error().describe());
      const auto& truth = seq->header.visit_truth;
      if (!truth || truth->room.empty() || !truth->pose) {
        return std::unexpected((dir / "sequence.toml").string() +
                               ": no [truth] room and pose (the protocol needs ground truth)");
      }
      if (seq->views.empty()) return std::unexpected(dir.string() + ": no views");
      auto params = core::pipeline::data_set_params_for(seq->header.rig, 1.0);
      if (!params) return std::unexpected(core_error(dir.string() + ": rig", params.error()));
      params->max_position_uncertainty_ft = options.max_position_uncertainty_ft;
      params->vertical = options.vertical;
      if (!have_rig) {
        rig_out = seq->header.rig;
        have_rig = true;
      }
      core::pipeline::DataSetBuilder builder(arena, seq->header.rig, *params);
      if (auto ok = builder.begin(); !ok) {
        return std::unexpected(core_error(dir.string() + ": data set", ok.error()));
      }
      for (const auto& view : seq->views) {
        const auto left_path = seq->file(view.left_image);
        const auto right_path = seq->file(view.right_image);
        auto left = imageio::read_image_u8(left_path);
        if (!left) return std::unexpected(left.error().describe());
        auto right = imageio::read_image_u8(right_path);
        if (!right) return std::unexpected(right.error().describe());
        const std::string where = dir.string() + " view " + std::to_string(view.index);
        if (auto ok =
                builder.match(core::ConstImageU8(left->view()), core::ConstImageU8(right->view()));
            !ok) {
          return std::unexpected(core_error(where + ": stereo matching", ok.error()));
        }
        if (auto ok = builder.extract(); !ok) {
          return std::unexpected(core_error(where + ": vertical edges", ok.error()));
        }
        if (auto ok = builder.add(view.reported_angle_deg); !ok) {
          return std::unexpected(core_error(where + ": heading", ok.error()));
        }
      }
      if (auto ok = builder.finish(); !ok) {
        return std::unexpected(core_error(dir.string() + ": floor grid", ok.error()));
      }
      SimVisit v;
      v.room = truth->room;
      v.visit = number;
      v.directory = dir;
      v.true_pose = {truth->pose->x_m * kFeetPerMetre, truth->pose->y_m * kFeetPerMetre,
                     truth->pose->theta_rad};
      v.edges.assign(builder.data_set_edges().begin(), builder.data_set_edges().end());
      v.views = builder.views();
      visits.push_back(std::move(v));
    }
  }
  if (visits.empty()) {
    return std::unexpected(options.tour_dir.string() + ": no visit-NN sequences");
  }
  return visits;
}

/// The visits' data sets on one grid (re-gridding the kept vertical edges, 4.3).
std::expected<std::vector<std::vector<DataPoint>>, std::string> grid_data_sets(
    const std::vector<SimVisit>& visits, const core::StereoRig& rig, double grid_size_ft,
    core::pipeline::PointPosition position, Arena& arena) {
  auto params = core::pipeline::data_set_params_for(rig, grid_size_ft);
  if (!params) {
    return std::unexpected(
        core_error("grid size " + std::to_string(grid_size_ft) + " ft", params.error()));
  }
  std::vector<std::vector<DataPoint>> out;
  for (const auto& v : visits) {
    auto& set = arena.features.data_set;
    auto ok = core::pipeline::build_data_set(v.edges, params->grid, position,
                                             arena.features.grid_cells, set);
    if (!ok) return std::unexpected(core_error(v.directory.string() + ": floor grid", ok.error()));
    out.emplace_back(set.items().begin(), set.items().end());
  }
  return out;
}

core::recognition::RecognitionParams recognition_params(
    const core::recognition::RecognitionParams& base, double grid_size_ft) {
  core::recognition::RecognitionParams p = base;
  p.grid_size_ft = grid_size_ft;
  return p;
}

/// Room name -> its visits in visit order; rooms in first-appearance order.
std::vector<std::pair<std::string, std::vector<std::size_t>>> rooms_of(
    const std::vector<SimVisit>& visits) {
  std::vector<std::pair<std::string, std::vector<std::size_t>>> rooms;
  for (std::size_t i = 0; i < visits.size(); ++i) {
    auto it = std::find_if(rooms.begin(), rooms.end(),
                           [&](const auto& r) { return r.first == visits[i].room; });
    if (it == rooms.end()) {
      rooms.emplace_back(visits[i].room, std::vector<std::size_t>{});
      it = rooms.end() - 1;
    }
    it->second.push_back(i);
  }
  return rooms;
}

/// Models 1..N of one room (Ch. 7, App. B): Model 1 from data set 1; data set k is brought into
/// the model frame by recognising it against Model k-1, or by the true transform when that
/// recognition fails (counted).
std::expected<RoomModels, std::string> build_room_models(
    const std::string& room, const std::vector<std::size_t>& room_visits,
    const std::vector<SimVisit>& visits, const std::vector<std::vector<DataPoint>>& data,
    double grid_size_ft, const core::model::UpdateParams& update,
    const core::recognition::RecognitionParams& recognition, Arena& arena) {
  RoomModels rm;
  rm.room = room;
  rm.visits = room_visits;
  auto& out = arena.model.updated;
  const std::size_t first = room_visits.front();
  if (auto ok = core::model::initialize_model(data[first], update, out); !ok) {
    return std::unexpected(core_error("Room " + room + " Model 1", ok.error()));
  }
  rm.models.emplace_back(out.items().begin(), out.items().end());
  rm.update_poses.push_back({});
  core::recognition::Recogniser rec(arena.recognition.scratch());
  const auto rparams = recognition_params(recognition, grid_size_ft);
  std::vector<DataPoint> moved;
  for (std::size_t k = 1; k < room_visits.size(); ++k) {
    const std::size_t vk = room_visits[k];
    const auto& previous = rm.models.back();
    Transform2 pose = true_pose_in_model(visits[first].true_pose, visits[vk].true_pose);
    bool recognised = false;
    if (!data[vk].empty() && !previous.empty() && rec.set_data(data[vk], rparams)) {
      auto m = rec.match(previous);
      if (!m) {
        return std::unexpected(recognition_error(
            "Room " + room + " Model " + std::to_string(k) + " vs " + visits[vk].directory.string(),
            m.error()));
      }
      if (m->recognised()) {
        pose = m->robot_pose;
        recognised = true;
      }
    }
    if (!recognised) rm.truth_fallbacks.push_back(static_cast<int>(k + 1));
    rm.update_poses.push_back(pose);
    moved.resize(data[vk].size());
    if (auto ok = core::model::transform_data_set(
            data[vk], core::Transform2{pose.x_ft, pose.y_ft, pose.theta_rad}, moved);
        !ok) {
      return std::unexpected(core_error(visits[vk].directory.string() + ": transform", ok.error()));
    }
    auto ok = core::model::update_model(previous, moved, grid_size_ft, update,
                                        arena.model.update_scratch(), out);
    if (!ok) {
      return std::unexpected(
          core_error("Room " + room + " Model " + std::to_string(k + 1), ok.error()));
    }
    rm.models.emplace_back(out.items().begin(), out.items().end());
  }
  return rm;
}

/// Every model of the rooms against every data set not used to build it (8.1). A room with N
/// visits has its Models 1..N-1 tested (the last data set stays out, as in the thesis), or its
/// one model when N = 1.
std::expected<std::vector<Trial>, std::string> run_trials(
    const std::vector<SimVisit>& visits, const SimGridRun& run,
    const core::recognition::RecognitionParams& recognition, Arena& arena) {
  std::vector<Trial> trials;
  core::recognition::Recogniser rec(arena.recognition.scratch());
  const auto rparams = recognition_params(recognition, run.grid_size_ft);
  core::recognition::SetFeatures features;
  for (std::size_t r = 0; r < run.rooms.size(); ++r) {
    const auto& rm = run.rooms[r];
    const std::size_t tested = std::max<std::size_t>(1, rm.models.size() - 1);
    const Transform2 home = visits[rm.visits.front()].true_pose;
    for (std::size_t k = 1; k <= tested; ++k) {
      const auto& model = rm.models[k - 1];
      const std::string label = "Room " + rm.room + " Model " + std::to_string(k);
      bool have_features = false;
      for (std::size_t j = 0; j < visits.size(); ++j) {
        const bool used = std::find(rm.visits.begin(), rm.visits.begin() + static_cast<long>(k),
                                    j) != rm.visits.begin() + static_cast<long>(k);
        if (used) continue;
        Trial t;
        t.model_room = r;
        t.model_number = static_cast<int>(k);
        t.data_visit = j;
        t.same_room = visits[j].room == rm.room;
        if (t.same_room) t.true_pose = true_pose_in_model(home, visits[j].true_pose);
        if (!run.data[j].empty() && !model.empty() && rec.set_data(run.data[j], rparams)) {
          if (!have_features) {
            if (auto ok = rec.compute_model_features(model, features); !ok) {
              return std::unexpected(recognition_error(label + " features", ok.error()));
            }
            have_features = true;
          }
          auto m = rec.match(model, &features);
          if (!m) {
            return std::unexpected(
                recognition_error(label + " vs " + visits[j].directory.string(), m.error()));
          }
          t.has_transform = m->has_transform();
          if (t.has_transform) {
            t.data_fraction = m->data_fraction;
            t.model_fraction = m->model_fraction;
            t.robot_pose = m->robot_pose;
          }
        }
        t.recognised = accepted(t, kThesisModelFraction, kThesisDataFraction);
        if (t.same_room && t.has_transform) {
          const PoseError e = pose_error(t.robot_pose, t.true_pose);
          t.position_error_ft = e.position_ft;
          t.heading_error_deg = e.heading_deg;
        }
        trials.push_back(t);
      }
    }
  }
  return trials;
}

std::expected<SimGridRun, std::string> run_grid(const std::vector<SimVisit>& visits,
                                                const core::StereoRig& rig, double grid_size_ft,
                                                const SimProtocolOptions& options, Arena& arena) {
  const core::recognition::RecognitionParams& recognition = options.recognition;
  const auto t0 = std::chrono::steady_clock::now();
  SimGridRun run;
  run.grid_size_ft = grid_size_ft;
  auto data = grid_data_sets(visits, rig, grid_size_ft, options.point_position, arena);
  if (!data) return std::unexpected(data.error());
  run.data = std::move(*data);
  for (const auto& [room, room_visits] : rooms_of(visits)) {
    auto rm = build_room_models(room, room_visits, visits, run.data, grid_size_ft,
                                core::model::UpdateParams{}, recognition, arena);
    if (!rm) return std::unexpected(rm.error());
    run.rooms.push_back(std::move(*rm));
  }
  auto trials = run_trials(visits, run, recognition, arena);
  if (!trials) return std::unexpected(trials.error());
  run.trials = std::move(*trials);
  run.seconds = seconds_since(t0);
  return run;
}

std::vector<core::features::DataPoint> to_model_frame(const std::vector<sim::world::Vec2>& poly,
                                                      const Transform2& room_from_model) {
  const Transform2 model_from_room = core::recognition::inverse(room_from_model);
  std::vector<DataPoint> out;
  for (const auto& p : poly) {
    const auto q = core::recognition::apply(model_from_room, {p.x, p.y});
    out.push_back({q.x_ft, q.y_ft, 1.0});
  }
  return out;
}

/// Room 914's crate (8.6) over the main run's Models 1..N.
CrateStudy crate_study(const SimProtocolOptions& options, const std::vector<SimVisit>& visits,
                       const SimGridRun& run) {
  CrateStudy cs;
  if (options.scenes_dir.empty()) {
    cs.note = "no scene directory given";
    return cs;
  }
  const auto path = options.scenes_dir / "room914.toml";
  auto scene = sim::world::load_scene(path);
  if (!scene) {
    cs.note = scene.error().describe();
    return cs;
  }
  const auto room = std::find_if(run.rooms.begin(), run.rooms.end(),
                                 [](const RoomModels& r) { return r.room == "914"; });
  if (room == run.rooms.end()) {
    cs.note = "no Room 914 in the tour";
    return cs;
  }
  std::optional<sim::world::Furniture> first_crate, moved_crate;
  for (int k = 1; k <= static_cast<int>(scene->visits.size()); ++k) {
    auto state = sim::world::scene_for_visit(*scene, k);
    if (!state) continue;
    const auto it = std::find_if(state->furniture.begin(), state->furniture.end(),
                                 [](const auto& f) { return f.id == "crate"; });
    if (it == state->furniture.end()) continue;
    if (!first_crate) {
      first_crate = *it;
      cs.appears_at_visit = k;
    } else if (!moved_crate && (std::fabs(it->center_ft.x - first_crate->center_ft.x) > 1e-6 ||
                                std::fabs(it->center_ft.y - first_crate->center_ft.y) > 1e-6)) {
      moved_crate = *it;
      cs.moved_at_visit = k;
    }
  }
  if (!first_crate || !moved_crate) {
    cs.note = path.string() + ": no crate that appears and later moves";
    return cs;
  }
  const Transform2 home = visits[room->visits.front()].true_pose;
  const auto old_poly = sim::world::footprint(*first_crate);
  const auto new_poly = sim::world::footprint(*moved_crate);
  cs.old_footprint = to_model_frame(old_poly, home);
  cs.new_footprint = to_model_frame(new_poly, home);
  // A square counts when its centre is within 3/4 of a square of the footprint: the crate's
  // vertical edges are its corners, on the footprint's boundary.
  const double tol = 0.75 * run.grid_size_ft;
  auto in_model_poly = [&](const std::vector<DataPoint>& poly, const ModelPoint& m) {
    std::vector<sim::world::Vec2> p;
    for (const auto& d : poly) p.push_back({d.x_ft, d.y_ft});
    return sim::world::inside_polygon(p, {m.x_ft, m.y_ft}, tol);
  };
  for (const auto& model : room->models) {
    double wo = 0.0, wn = 0.0;
    int po = 0, pn = 0;
    for (const auto& m : model) {
      if (in_model_poly(cs.old_footprint, m)) {
        wo += m.weight;
        ++po;
      }
      if (in_model_poly(cs.new_footprint, m)) {
        wn += m.weight;
        ++pn;
      }
    }
    cs.old_weight.push_back(wo);
    cs.new_weight.push_back(wn);
    cs.old_points.push_back(po);
    cs.new_points.push_back(pn);
  }
  cs.available = true;
  cs.note = "footprints from " + path.filename().string() + " (visit " +
            std::to_string(cs.appears_at_visit) + " and visit " +
            std::to_string(cs.moved_at_visit) + "), squares within " + std::to_string(tol) +
            " ft of them";
  return cs;
}

}  // namespace

core::recognition::RecognitionParams sim_recognition_params() noexcept {
  return core::pipeline::recognition_params_for(core::pipeline::PointPosition::feature_mean);
}

bool accepted(const Trial& trial, double min_model_fraction, double min_data_fraction) noexcept {
  if (!trial.has_transform) return false;
  core::recognition::RecognitionParams p;
  p.min_model_fraction = min_model_fraction;
  p.min_data_fraction = min_data_fraction;
  return core::recognition::passes_recognition_test(trial.data_fraction, trial.model_fraction, p);
}

namespace {
void count_into(TrialCounts& c, const Trial& t, bool accept) {
  ++c.trials;
  if (t.same_room) {
    ++c.same_room;
    if (accept) {
      ++c.true_positives;
    } else {
      ++c.false_negatives;
    }
  } else if (accept) {
    ++c.false_positives;
  }
}
}  // namespace

std::vector<TrialCounts> counts_per_model(const std::vector<Trial>& trials,
                                          double min_model_fraction, double min_data_fraction) {
  int max_k = 0;
  for (const auto& t : trials) max_k = std::max(max_k, t.model_number);
  std::vector<TrialCounts> out(static_cast<std::size_t>(max_k));
  for (const auto& t : trials) {
    if (t.model_number < 1) continue;
    count_into(out[static_cast<std::size_t>(t.model_number - 1)], t,
               accepted(t, min_model_fraction, min_data_fraction));
  }
  return out;
}

TrialCounts count_trials(const std::vector<Trial>& trials, double min_model_fraction,
                         double min_data_fraction) {
  TrialCounts c;
  for (const auto& t : trials) count_into(c, t, accepted(t, min_model_fraction, min_data_fraction));
  return c;
}

namespace {
template <class Accept>
int lowest_pct(const std::vector<Trial>& trials, Accept accept_at) {
  for (int pct = 0; pct <= 100; ++pct) {
    const double f = pct / 100.0;
    const bool any_fp = std::any_of(trials.begin(), trials.end(), [&](const Trial& t) {
      return !t.same_room && accept_at(t, f);
    });
    if (!any_fp) return pct;
  }
  return 101;
}
}  // namespace

int lowest_model_threshold_pct(const std::vector<Trial>& trials, double min_data_fraction) {
  return lowest_pct(trials,
                    [&](const Trial& t, double f) { return accepted(t, f, min_data_fraction); });
}

int lowest_data_threshold_pct(const std::vector<Trial>& trials, double min_model_fraction) {
  return lowest_pct(trials,
                    [&](const Trial& t, double f) { return accepted(t, min_model_fraction, f); });
}

Transform2 true_pose_in_model(const Transform2& model_home, const Transform2& data_home) noexcept {
  Transform2 t = core::recognition::compose(core::recognition::inverse(model_home), data_home);
  t.theta_rad = core::recognition::wrap_angle(t.theta_rad);
  return t;
}

PoseError pose_error(const Transform2& estimated, const Transform2& truth) noexcept {
  const core::PoseDifference d = core::pose_difference(estimated, truth);
  return {.position_ft = d.distance_ft, .heading_deg = d.angle_rad * 180.0 / std::numbers::pi};
}

LocalisationStats localisation_stats(const std::vector<Trial>& trials, double min_model_fraction,
                                     double min_data_fraction) {
  std::vector<double> ft, deg;
  for (const auto& t : trials) {
    if (!t.same_room || !accepted(t, min_model_fraction, min_data_fraction)) continue;
    ft.push_back(t.position_error_ft);
    deg.push_back(t.heading_error_deg);
  }
  LocalisationStats s;
  s.accepted = static_cast<int>(ft.size());
  if (ft.empty()) return s;
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  s.median_ft = median(ft);
  s.median_deg = median(deg);
  s.max_ft = *std::max_element(ft.begin(), ft.end());
  s.max_deg = *std::max_element(deg.begin(), deg.end());
  return s;
}

SimSummary summarise(const SimProtocolResult& result) {
  SimSummary s;
  s.visits = static_cast<int>(result.visits.size());
  if (result.grids.empty()) return s;
  const SimGridRun& run = result.grids.front();
  s.grid_size_ft = run.grid_size_ft;
  const TrialCounts all = count_trials(run.trials, kThesisModelFraction, kThesisDataFraction);
  s.trials = all.trials;
  s.same_room_trials = all.same_room;
  s.false_positives = all.false_positives;
  s.false_negatives = all.false_negatives;
  const auto per = counts_per_model(run.trials, kThesisModelFraction, kThesisDataFraction);
  if (!per.empty()) s.fn_rate_model1 = per[0].fn_rate_same();
  TrialCounts from5;
  for (std::size_t k = 5; k <= per.size(); ++k) {
    const auto& c = per[k - 1];
    if (c.same_room > 0)
      s.max_fn_rate_from_model5 = std::max(s.max_fn_rate_from_model5, c.fn_rate_same());
    from5.same_room += c.same_room;
    from5.false_negatives += c.false_negatives;
  }
  s.fn_rate_from_model5 = from5.fn_rate_same();
  s.lowest_model_threshold_pct = lowest_model_threshold_pct(run.trials, kThesisDataFraction);
  s.lowest_data_threshold_pct = lowest_data_threshold_pct(run.trials, kThesisModelFraction);
  s.localisation = localisation_stats(run.trials, kThesisModelFraction, kThesisDataFraction);
  for (const auto& r : run.rooms) s.truth_fallbacks += static_cast<int>(r.truth_fallbacks.size());
  s.bar_no_false_positive = s.false_positives == 0 && s.trials > 0;
  s.bar_fn_model1 = !per.empty() && per[0].same_room > 0 && s.fn_rate_model1 <= 0.14;
  s.bar_fn_from_model5 = per.size() >= 5 && s.max_fn_rate_from_model5 <= 0.05;
  s.bar_localisation_median = s.localisation.accepted > 0 && s.localisation.median_ft <= 0.5 &&
                              s.localisation.median_deg <= 3.0;
  s.bar_localisation_max =
      s.localisation.accepted > 0 && s.localisation.max_ft <= 1.0 && s.localisation.max_deg <= 10.0;
  return s;
}

std::expected<SimProtocolResult, std::string> run_sim_protocol(const SimProtocolOptions& options,
                                                               const SimProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (options.grid_sizes_ft.empty()) return std::unexpected("no grid sizes to run");
  auto arena = std::make_unique<Arena>();
  SimProtocolResult result;
  result.recognition = options.recognition;
  result.point_position = options.point_position;
  result.max_position_uncertainty_ft = options.max_position_uncertainty_ft;
  core::StereoRig rig{};
  auto visits = load_visits(options, *arena, rig, progress);
  if (!visits) return std::unexpected(visits.error());
  result.visits = std::move(*visits);
  const double seconds_data = seconds_since(t0);

  for (const double g : options.grid_sizes_ft) {
    if (progress) progress("trials at grid " + std::to_string(g) + " ft");
    auto run = run_grid(result.visits, rig, g, options, *arena);
    if (!run) return std::unexpected(run.error());
    result.grids.push_back(std::move(*run));
  }

  // 8.7: Room 914's Model 12 for each rise time, hysteresis and weight function.
  const SimGridRun& main = result.grids.front();
  const auto rooms = rooms_of(result.visits);
  const auto room914 =
      std::find_if(rooms.begin(), rooms.end(), [](const auto& r) { return r.first == "914"; });
  if (room914 != rooms.end()) {
    if (progress) progress("update parameter sweep (Room 914)");
    const std::vector<std::uint32_t> rises =
        options.quick ? std::vector<std::uint32_t>{1, 4, 8}
                      : std::vector<std::uint32_t>{1, 2, 3, 4, 5, 6, 7, 8};
    const std::vector<std::uint32_t> hysteresis = options.quick
                                                      ? std::vector<std::uint32_t>{1, 3, 5}
                                                      : std::vector<std::uint32_t>{1, 2, 3, 4, 5};
    for (const auto fn :
         {core::model::WeightFunction::linear, core::model::WeightFunction::exponential}) {
      for (const auto h : hysteresis) {
        for (const auto tr : rises) {
          UpdateVariant v;
          v.params.rise_time = tr;
          v.params.hysteresis = h;
          v.params.weight_function = fn;
          auto rm = build_room_models(room914->first, room914->second, result.visits, main.data,
                                      main.grid_size_ft, v.params, options.recognition, *arena);
          if (!rm) return std::unexpected(rm.error());
          v.final_model = rm->models.back();
          v.truth_fallbacks = static_cast<int>(rm->truth_fallbacks.size());
          result.update_variants.push_back(std::move(v));
        }
      }
    }
  }
  result.crate = crate_study(options, result.visits, main);
  result.summary = summarise(result);
  result.summary.seconds_data_sets = seconds_data;
  result.summary.seconds_total = seconds_since(t0);
  return result;
}

}  // namespace marvel::eval
