// The host simulator's main job (see tour.hpp).
#include "tour.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <system_error>
#include <vector>

#include "core_arenas.hpp"
#include "marvel/core/perf.hpp"
#include "marvel/core/transform2.hpp"
#include "marvel/drivers/file_storage.hpp"
#include "marvel/drivers/monotonic_clock.hpp"
#include "marvel/sim/sequence/replay.hpp"
#include "marvel/sim/sequence/sequence_reader.hpp"
#include "marvel/sim/sim_clock.hpp"
#include "mission.hpp"
#include "model_store.hpp"
#include "text.hpp"

namespace marvel::firmware {

namespace fs = std::filesystem;

namespace {

constexpr double kFtPerM = 1.0 / 0.3048;

int trailing_number(const std::string& s) {
  std::size_t i = s.size();
  while (i > 0 && s[i - 1] >= '0' && s[i - 1] <= '9') --i;
  if (i == s.size()) return 0;
  return std::stoi(s.substr(i, std::min<std::size_t>(s.size() - i, 6)));
}

/// A ground-truth pose (room frame, metres) as a floor transform in feet.
core::Transform2 in_feet(const hal::Pose2& p) {
  return {p.x_m * kFtPerM, p.y_m * kFtPerM, p.theta_rad};
}

/// True pose of recording `data`'s home frame in recording `model`'s home frame (feet,
/// radians), from the visits' ground truth: inverse(model) after data.
core::Transform2 true_relative_pose(const hal::Pose2& model, const hal::Pose2& data) {
  core::Transform2 t = core::compose(core::inverse(in_feet(model)), in_feet(data));
  t.theta_rad = core::wrap_angle(t.theta_rad);
  return t;
}

}  // namespace

std::expected<std::vector<TourVisit>, std::string> list_tour(const fs::path& tour) {
  std::error_code ec;
  if (!fs::is_directory(tour, ec)) {
    return std::unexpected(tour.string() + ": no such tour directory");
  }
  std::vector<TourVisit> visits;
  auto add = [&](const fs::path& dir) {
    TourVisit v;
    v.directory = dir;
    const fs::path rel = fs::relative(dir, tour, ec);
    v.label = rel.empty() || rel == "." ? dir.filename().string() : rel.generic_string();
    v.group = rel.empty() || rel == "." ? v.label : rel.begin()->string();
    v.index = trailing_number(dir.filename().string());
    visits.push_back(v);
  };
  if (fs::exists(tour / "sequence.toml", ec)) {
    add(tour);
    return visits;
  }
  std::vector<fs::path> level1;
  for (const auto& e : fs::directory_iterator(tour, ec)) {
    if (e.is_directory()) level1.push_back(e.path());
  }
  std::sort(level1.begin(), level1.end());
  for (const fs::path& d : level1) {
    if (fs::exists(d / "sequence.toml", ec)) {
      add(d);
      continue;
    }
    std::vector<fs::path> level2;
    for (const auto& e : fs::directory_iterator(d, ec)) {
      if (e.is_directory() && fs::exists(e.path() / "sequence.toml", ec))
        level2.push_back(e.path());
    }
    std::sort(level2.begin(), level2.end());
    for (const fs::path& s : level2) add(s);
  }
  if (visits.empty()) return std::unexpected(tour.string() + ": no recorded sequence in the tour");
  std::stable_sort(visits.begin(), visits.end(), [](const TourVisit& a, const TourVisit& b) {
    return a.index != b.index ? a.index < b.index : a.group < b.group;
  });
  return visits;
}

std::expected<BoardTour, std::string> board_tour(const boards::BoardConfig& board,
                                                 const fs::path& tour_option,
                                                 std::optional<std::size_t> max_visits) {
  const fs::path tour = !tour_option.empty()     ? tour_option
                        : board.devices.sequence ? board.devices.sequence->directory
                                                 : fs::path{};
  if (tour.empty()) {
    std::string why = "board ";
    why += board.board.name;
    why +=
        " has no [devices.sequence] to replay (on a robot, --console runs visits from its "
        "devices on command)";
    return std::unexpected(why);
  }
  auto visits = list_tour(tour);
  if (!visits) {
    return std::unexpected(visits.error() + " (render it with: marvel-render tour --scenes " +
                           "sim/scenes --out " + tour.string() + ")");
  }
  if (max_visits && visits->size() > *max_visits) visits->resize(*max_visits);
  return BoardTour{tour, std::move(*visits)};
}

int with_mission(const boards::BoardConfig& board, bool fresh, std::ostream& out, std::ostream& err,
                 const std::function<int(MissionContext&)>& job) {
  const auto* storage_cfg = std::get_if<boards::FileStorageConfig>(&board.devices.storage);
  if (storage_cfg == nullptr) {
    err << "marvel: devices.storage: the main job needs file storage\n";
    return 2;
  }
  auto config = mission_config_for(board);
  if (!config) {
    err << "marvel: " << config.error() << '\n';
    return 2;
  }
  std::error_code mk;
  fs::create_directories(storage_cfg->directory, mk);  // FileStorage creates the last level only
  auto storage = drivers::FileStorage::open(storage_cfg->directory.string());
  if (!storage) {
    err << "marvel: devices.storage: cannot open " << storage_cfg->directory.string() << ": "
        << hal::to_string(storage.error()) << '\n';
    return 2;
  }
  return with_core_arena(board.capacity->name,
                         [&]<class Arena>(Arena& arena) -> int {
                           constexpr const core::CapacityProfile& P = Arena::kProfile;
                           ModelStore store = make_model_store<P>(*storage);
                           core::PerfCounters perf;
                           board.budgets.apply_to(perf);
                           Mission mission(*config, arena, store, perf);
                           if (!fresh) {
                             auto loaded = mission.load();
                             if (!loaded) {
                               err << "marvel: " << loaded.error()
                                   << "; the saved database is kept; run with --fresh to start a "
                                      "new one\n";
                               return 1;
                             }
                             out << "models: " << loaded->models << " loaded (" << loaded->points
                                 << " points, " << loaded->edges << " map connections) from "
                                 << store.blob_name() << '\n';
                           } else {
                             out << "models: starting from an empty database (--fresh)\n";
                           }
                           MissionContext context{mission, store, perf};
                           return job(context);
                         })
      .value_or(2);
}

bool append_visit_lines(const VisitReport& r, std::string_view truth_note,
                        std::span<const double> true_angles, std::vector<std::string>& lines) {
  bool ok = true;
  std::string line = printf_string("visit %-14s %-10s", r.label.c_str(),
                                   std::string(to_string(r.decision)).c_str());
  if (r.decision == Decision::failed || r.decision == Decision::aborted) {
    ok = false;
    line += r.decision == Decision::failed ? " error: " : " ";
    line += r.error;
  } else {
    line += printf_string(" %-9s", r.model_name.c_str());
    if (r.decision == Decision::recognised) {
      line += printf_string(
          " pose x %+6.2f ft y %+6.2f ft heading %+7.2f deg  data %3.0f%% model "
          "%3.0f%%",
          r.pose.x_ft, r.pose.y_ft, r.pose.theta_rad * 180.0 / std::numbers::pi,
          100.0 * r.data_fraction, 100.0 * r.model_fraction);
    } else if (r.decision == Decision::ambiguous) {
      line += printf_string(" %zu contenders", r.contenders.size());
    }
    line += printf_string("  %u pts, %u models", r.data_points, r.models);
    line += truth_note;
  }
  lines.push_back(line);
  auto ms = [&](core::Stage s) {
    return static_cast<double>(r.stage_ns[static_cast<std::size_t>(s)]) / 1e6;
  };
  lines.push_back(printf_string(
      "      times ms: matching %.1f, vertical edges %.1f, assembly %.2f, grid "
      "%.2f, recognition %.2f, update %.2f, save %.2f",
      ms(core::Stage::matching), ms(core::Stage::vertical_edges), ms(core::Stage::view_assembly),
      ms(core::Stage::floor_grid), ms(core::Stage::recognition), ms(core::Stage::model_update),
      ms(core::Stage::persistence)));
  if (r.turn.steps > 0) {
    const VisitReport::Turn& t = r.turn;
    std::string turn = printf_string(
        "      turn: %u steps: %u from edges, %u from profiles, %u from weak "
        "profiles, %u by the loop closure, %u odometry (residual %+.2f deg%s); %u "
        "bare views",
        t.steps, t.from_edges, t.from_profiles, t.from_weak_profiles, t.by_loop_closure, t.odometry,
        t.residual_deg, t.consistent ? "" : ", inconsistent", t.bare_views);
    if (!true_angles.empty() && true_angles.size() == t.headings_deg.size()) {
      double worst = 0.0;
      for (std::size_t k = 0; k < true_angles.size(); ++k) {
        const double e =
            std::remainder(t.headings_deg[k] - (true_angles[k] - true_angles[0]), 360.0);
        worst = std::max(worst, std::fabs(e));
      }
      turn += printf_string("; headings max error %.2f deg", worst);
    }
    lines.push_back(turn);
  }
  if (!r.error.empty() && r.decision != Decision::failed && r.decision != Decision::aborted) {
    lines.push_back("      warning: " + r.error);
    ok = false;
  }
  return ok;
}

TourPlayer::Played TourPlayer::play_next(Mission& mission) {
  Played played;
  const std::size_t index = next_++;
  const TourVisit& v = visits_[index];
  const auto fail = [&](const std::string& what) {
    played.report.label = v.label;
    played.report.error = what;
    played.recording_error = true;
    ++failures_;
    return played;
  };
  auto seq = sim::read_sequence(v.directory);
  if (!seq) return fail(seq.error().describe());
  const std::optional<sim::VisitTruth> truth = seq->header.visit_truth;
  // The views' true angles, when the recording has them all (robot turning).
  std::vector<double> true_angles;
  for (const sim::SequenceView& sv : seq->views) {
    if (sv.truth.angle_deg) true_angles.push_back(*sv.truth.angle_deg);
  }
  if (true_angles.size() != seq->views.size()) true_angles.clear();
  sim::SimClock sim_clock(1'000'000'000);
  sim::ReplayConfig rc;
  rc.speed_deg_per_s = board_.acquisition.speed_deg_per_s > 0 ? board_.acquisition.speed_deg_per_s
                                                              : rc.speed_deg_per_s;
  auto session = sim::ReplaySession::open(std::move(*seq), sim_clock, rc);
  if (!session) return fail(session.error().describe());
  sim::ReplayStereoCamera camera(*session);
  sim::ReplayTurntable turntable(*session);
  sim::ReplayOdometry odometry(*session);
  drivers::MonotonicClock wall;
  MissionDevices devices{camera, turntable, &odometry, sim_clock, wall};
  played.report = mission.run_visit(devices, v.label);
  const VisitReport& r = played.report;
  if (r.decision == Decision::aborted) {
    // Not made: the next play replays it.
    next_ = index;
    append_visit_lines(r, {}, {}, played.lines);
    return played;
  }
  ++decisions_[std::string(to_string(r.decision))];

  // Truth, when the recording has it.
  std::string truth_note;
  if (truth && !truth->room.empty() && r.decision != Decision::failed) {
    if (r.decision == Decision::new_place) {
      truth_of_place_[r.model_id] = {truth->room, truth->pose};
    }
    auto it = truth_of_place_.find(r.model_id);
    if (r.decision == Decision::recognised && it != truth_of_place_.end()) {
      ++judged_;
      const bool same = it->second.room == truth->room;
      correct_ += same ? 1 : 0;
      truth_note = same ? "  [truth: room " + truth->room + ", correct"
                        : "  [truth: room " + truth->room + ", WRONG (place is room " +
                              it->second.room + ")";
      if (same && it->second.pose && truth->pose) {
        const core::PoseDifference e =
            core::pose_difference(r.pose, true_relative_pose(*it->second.pose, *truth->pose));
        truth_note += printf_string(", pose error %.2f ft %.1f deg", e.distance_ft,
                                    e.angle_rad * 180.0 / std::numbers::pi);
      }
      truth_note += "]";
    } else if (r.decision == Decision::new_place) {
      truth_note = "  [truth: room " + truth->room + "]";
    }
  }
  played.ok = append_visit_lines(r, truth_note, true_angles, played.lines);
  if (!played.ok) ++failures_;
  return played;
}

int run_tour(const boards::BoardConfig& board, const TourOptions& options, std::ostream& out,
             std::ostream& err) {
  auto tour = board_tour(board, options.tour, options.max_visits);
  if (!tour) {
    err << "marvel: " << tour.error() << '\n';
    return 2;
  }
  return with_mission(board, options.fresh, out, err, [&](MissionContext& ctx) -> int {
    TourPlayer player(board, std::move(*tour));
    out << "tour: " << player.visits().size() << " visits from " << player.directory().string()
        << '\n';
    drivers::MonotonicClock clock;
    drivers::ServiceNotifier none;
    drivers::ServiceNotifier& service = options.service ? *options.service : none;
    (void)service.ready(printf_string("tour of %zu visits", player.visits().size()));
    while (!player.done()) {
      (void)service.keep_alive(clock.now_ns());
      const TourPlayer::Played p = player.play_next(ctx.mission);
      if (p.recording_error) err << "marvel: " << p.report.label << ": " << p.report.error << '\n';
      for (const std::string& l : p.lines) out << l << '\n';
      if (!p.lines.empty()) (void)service.status(p.lines.front());
    }
    out << "summary: " << player.visits().size() << " visits;";
    for (const auto& [name, n] : player.decisions()) out << ' ' << name << ' ' << n << ';';
    out << " models " << ctx.mission.database().size() << "; map connections "
        << ctx.mission.map().size() << '\n';
    if (player.judged() > 0) {
      out << "truth: " << player.correct() << " of " << player.judged()
          << " recognitions are the right room\n";
    }
    return player.failures() == 0 ? 0 : 1;
  });
}

}  // namespace marvel::firmware
