// The mission of one visit (see mission.hpp).
#include "mission.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "marvel/core/model/transform.hpp"
#include "marvel/hal/stage_timer.hpp"

namespace marvel::firmware {

namespace cr = core::recognition;
namespace cm = core::model;

std::string_view to_string(Decision decision) noexcept {
  switch (decision) {
    case Decision::recognised: return "recognised";
    case Decision::new_place: return "new";
    case Decision::ambiguous: return "ambiguous";
    case Decision::failed: return "failed";
    case Decision::aborted: return "aborted";
  }
  return "failed";
}

std::expected<MissionConfig, std::string> mission_config_for(const boards::BoardConfig& board) {
  MissionConfig c;
  c.acquisition = board.acquisition;
  c.rig = board.rig;
  auto ds = core::pipeline::data_set_params_for(board.rig, board.grid.size_ft);
  if (!ds)
    return std::unexpected(std::string("rig or grid.size_ft unusable for the data set stages"));
  c.data_set = *ds;
  // A robot turning in place measures each view's rotation (2.3.5) and closes the full turn.
  c.data_set.turn.measure = board.acquisition.mode == boards::AcquisitionMode::robot_turning;
  // The parameters the thesis protocol was measured with for these data points.
  c.places.recognition = core::pipeline::recognition_params_for(c.data_set.point_position);
  c.places.recognition.grid_size_ft = board.grid.size_ft;
  if (auto ok = cr::validate(c.places.recognition); !ok) {
    return std::unexpected("recognition parameters: " + std::string(ok.error().where) + ": " +
                           std::string(core::to_string(ok.error().code)));
  }
  if (auto ok = cm::validate(c.places.update); !ok) {
    return std::unexpected(std::string("model update parameters out of range"));
  }
  // A full turn at the board's speed bounds one move; homing may take a full turn plus search.
  const double speed =
      board.acquisition.speed_deg_per_s > 0.0 ? board.acquisition.speed_deg_per_s : 10.0;
  c.move_timeout_ns = static_cast<std::uint64_t>((360.0 / speed + 5.0) * 1e9);
  c.home_timeout_ns = 2 * c.move_timeout_ns;
  return c;
}

namespace {

std::string core_error(std::string_view stage, core::Error e) {
  std::string s(stage);
  s += ": ";
  s += core::to_string(e);
  return s;
}

std::string recognition_error(std::string_view stage, const cr::RecognitionError& e) {
  std::string s(stage);
  s += ": ";
  s += e.where;
  if (e.index != cr::RecognitionError::kNoIndex) {
    s += '[';
    s += std::to_string(e.index);
    s += ']';
  }
  s += ": ";
  s += core::to_string(e.code);
  return s;
}

/// Per-stage totals of the counters (what a visit booked is the difference).
std::array<std::uint64_t, core::kStageCount> stage_totals(const core::PerfCounters& perf) {
  std::array<std::uint64_t, core::kStageCount> totals{};
  for (std::size_t i = 0; i < core::kStageCount; ++i) {
    totals[i] = perf.stats(static_cast<core::Stage>(i)).total_ns;
  }
  return totals;
}

}  // namespace

std::expected<cm::DecodeSummary, std::string> Mission::load() {
  auto loaded = store_.load(places_.database(), places_.map());
  if (loaded) {
    places_.invalidate();
    return *loaded;
  }
  if (loaded.error().kind == ModelStoreError::Kind::storage &&
      loaded.error().storage_error == hal::Error::not_found) {
    return cm::DecodeSummary{};
  }
  return std::unexpected(loaded.error().message);
}

AcquisitionSettings acquisition_settings(const MissionConfig& config) noexcept {
  AcquisitionSettings settings;
  settings.views = config.acquisition.views;
  settings.step_angle_deg = config.acquisition.step_angle_deg;
  settings.home_timeout_ns = config.home_timeout_ns;
  settings.move_timeout_ns = config.move_timeout_ns;
  settings.capture_timeout_ns = config.capture_timeout_ns;
  return settings;
}

bool Mission::acquire_data_set(MissionDevices& d, VisitReport& r) {
  if (auto ok = builder_.begin(); !ok) {
    r.error = core_error("data set", ok.error());
    return false;
  }
  if (!image_fits_) {
    r.error = "acquisition: the rig's image size is larger than the capacity profile's";
    return false;
  }
  // Each view as it arrives: matching, vertical edges, view assembly (in the arena; error text
  // is composed only on the way out).
  const auto on_view = [&](const AcquiredView& view) -> bool {
    perf_.record(core::Stage::acquire, view.acquire_ns);
    const auto failed = [&](std::string_view stage, core::Error e) {
      r.error = core_error(std::string(stage) + " of view " + std::to_string(view.index), e);
      return false;
    };
    {
      hal::StageTimer timer(perf_, core::Stage::matching, d.timing_clock);
      if (auto ok = builder_.match(view.left, view.right); !ok) {
        return failed("matching", ok.error());
      }
    }
    {
      hal::StageTimer timer(perf_, core::Stage::vertical_edges, d.timing_clock);
      if (auto ok = builder_.extract(); !ok) return failed("vertical edges", ok.error());
    }
    hal::StageTimer timer(perf_, core::Stage::view_assembly, d.timing_clock);
    // The stage's reported angle (thesis 2.3.5: the turntable's own position; for a robot
    // turning in place the rough angle its rotation is measured around).
    auto added = builder_.add(view.reported_deg);
    if (!added) return failed("view assembly", added.error());
    r.matched_edgels += added->matched_edgels;
    if (added->bare_view) ++r.turn.bare_views;
    ++r.views;
    return true;
  };
  const AcquisitionDevices devices{d.camera,       d.turntable,     d.odometry,
                                   d.device_clock, &d.timing_clock, progress_};
  if (!acquisition_.run(devices, on_view)) {
    const AcquisitionFailure& f = *acquisition_.failure();
    if (f.error == hal::Error::cancelled) {
      r.decision = Decision::aborted;
      r.error = "at " + f.where();
    } else if (f.stage != AcquisitionStage::view_callback) {
      r.error = "acquisition: " + f.describe();
    }
    return false;
  }
  if (!go_on(VisitPhase::floor_grid, "before the floor grid", r)) return false;
  bool good = true;
  {
    hal::StageTimer timer(perf_, core::Stage::floor_grid, d.timing_clock);
    if (auto grid = builder_.finish(); !grid) {
      r.error = core_error("floor grid", grid.error());
      good = false;
    }
  }
  r.vertical_edges = static_cast<std::uint32_t>(builder_.data_set_edges().size());
  r.data_points = static_cast<std::uint32_t>(builder_.data_set().size());
  if (config_.data_set.turn.measure) {
    using core::features::RotationSource;
    for (const core::features::ViewRotation& step : builder_.view_rotations()) {
      ++r.turn.steps;
      switch (step.source) {
        case RotationSource::edges: ++r.turn.from_edges; break;
        case RotationSource::profiles: ++r.turn.from_profiles; break;
        case RotationSource::weak_profiles: ++r.turn.from_weak_profiles; break;
        case RotationSource::loop_closure: ++r.turn.by_loop_closure; break;
        case RotationSource::odometry: ++r.turn.odometry; break;
      }
    }
    r.turn.residual_deg = builder_.loop_closure().residual_deg;
    r.turn.consistent = builder_.loop_closure().consistent;
    r.turn.headings_deg.assign(builder_.view_headings().begin(), builder_.view_headings().end());
  }
  return good;
}

bool Mission::decide(MissionDevices& d, VisitReport& r) {
  if (builder_.data_set().empty()) {
    r.error = "data set: no floor data points (no vertical edges found in any view)";
    return false;
  }
  std::expected<core::pipeline::PlaceDecision, core::pipeline::PlaceError> decided;
  {
    // Recognition and update are one step here; their time is booked to recognition.
    hal::StageTimer timer(perf_, core::Stage::recognition, d.timing_clock);
    decided = places_.process(builder_.data_set(), places_.database().last_stamp() + 1);
  }
  if (!decided) {
    const auto& e = decided.error();
    cr::RecognitionError re{e.code, e.where, e.index};
    r.error = recognition_error(core::pipeline::to_string(e.step), re);
    return false;
  }
  const core::pipeline::PlaceDecision& p = *decided;
  switch (p.verdict) {
    case core::pipeline::PlaceVerdict::recognised: r.decision = Decision::recognised; break;
    case core::pipeline::PlaceVerdict::new_place: r.decision = Decision::new_place; break;
    case core::pipeline::PlaceVerdict::ambiguous: r.decision = Decision::ambiguous; break;
  }
  r.model_id = p.place;
  r.pose = p.pose;
  r.data_fraction = p.data_fraction;
  r.model_fraction = p.model_fraction;
  r.candidates = p.candidates;
  r.passed = p.passed;
  r.near_misses = p.near_misses;
  r.contenders.assign(p.contenders.begin(), p.contenders.end());
  if (const cm::ModelRecord* rec = places_.database().find(r.model_id); rec != nullptr) {
    r.model_name = std::string(rec->name.view());
    r.model_points = rec->point_count;
  }
  r.models = static_cast<std::uint32_t>(places_.database().size());
  return true;
}

void Mission::save(MissionDevices& d, VisitReport& r) {
  {
    hal::StageTimer timer(perf_, core::Stage::persistence, d.timing_clock);
    auto saved = store_.save(places_.database(), places_.map());
    if (saved) {
      r.saved_bytes = *saved;
    } else {
      r.error = "persistence: " + saved.error().message;
    }
  }
}

bool Mission::go_on(VisitPhase phase, std::string_view where, VisitReport& r) {
  // After the views: the table stands on the last one.
  const int last = config_.acquisition.views - 1;
  if (!progress_ || progress_(VisitProgress{phase, last, config_.acquisition.views,
                                            config_.acquisition.step_angle_deg * last})) {
    return true;
  }
  r.decision = Decision::aborted;
  r.error = where;
  return false;
}

void Mission::visit(MissionDevices& d, VisitReport& r) {
  if (!acquire_data_set(d, r)) return;
  if (!go_on(VisitPhase::recognition, "before recognition", r)) return;
  if (!decide(d, r)) {
    r.decision = Decision::failed;
    return;
  }
  if (r.decision != Decision::ambiguous) save(d, r);
}

VisitReport Mission::run_visit(MissionDevices& d, const std::string& label) {
  VisitReport r;
  r.label = label;
  r.decision = Decision::failed;
  const auto before = stage_totals(perf_);
  visit(d, r);
  const auto after = stage_totals(perf_);
  for (std::size_t i = 0; i < core::kStageCount; ++i) r.stage_ns[i] = after[i] - before[i];
  return r;
}

}  // namespace marvel::firmware
