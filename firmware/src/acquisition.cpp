// One 360-degree acquisition: homing, the allocation-free view loop, failures as plain data.
#include "acquisition.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "marvel/hal/turntable_wait.hpp"

namespace marvel::firmware {
namespace {

constinit LoopProbe g_probe{};

}  // namespace

void set_loop_probe(const LoopProbe& probe) noexcept { g_probe = probe; }

std::string_view to_string(AcquisitionStage stage) noexcept {
  switch (stage) {
    case AcquisitionStage::home: return "home";
    case AcquisitionStage::camera_start: return "camera start";
    case AcquisitionStage::move: return "move";
    case AcquisitionStage::capture: return "capture";
    case AcquisitionStage::view_callback: return "view processing";
  }
  return "acquisition";
}

std::string_view to_string(VisitPhase phase) noexcept {
  switch (phase) {
    case VisitPhase::home: return "home";
    case VisitPhase::move: return "move";
    case VisitPhase::capture: return "capture";
    case VisitPhase::processing: return "processing";
    case VisitPhase::floor_grid: return "floor_grid";
    case VisitPhase::recognition: return "recognition";
  }
  return "visit";
}

std::string AcquisitionFailure::where() const {
  std::string text;
  if (view >= 0) {
    char at[64];
    std::snprintf(at, sizeof at, "view %d (%g deg): ", view, angle_deg);
    text = at;
  }
  text += to_string(stage);
  return text;
}

std::string AcquisitionFailure::describe() const {
  std::string text = where();
  text += ": ";
  text += hal::to_string(error);
  if (detail_size > 0) {
    text += " (";
    text.append(detail.data(), detail_size);
    text += ')';
  }
  return text;
}

Acquisition::Acquisition(const AcquisitionSettings& settings, core::ImageSize image)
    : settings_(settings), image_(image) {
  settings_.views = std::clamp(settings_.views, 1, kMaxViews);
  const auto views = static_cast<std::size_t>(settings_.views);
  const std::size_t pixels = image.pixels();
  pixels_.assign(pixels * 2 * views, 0);
  records_.resize(views);
  for (std::size_t v = 0; v < views; ++v) {
    std::uint8_t* left = pixels_.data() + 2 * v * pixels;
    records_[v].left = core::ImageU8{left, image.width, image.height, image.width};
    records_[v].right = core::ImageU8{left + pixels, image.width, image.height, image.width};
  }
}

bool Acquisition::fail(AcquisitionStage stage, int view, double angle_deg,
                       hal::Error error) noexcept {
  failure_ = AcquisitionFailure{stage, view, angle_deg, error};
  return false;
}

bool Acquisition::fail_turntable(const hal::Turntable& turntable, AcquisitionStage stage, int view,
                                 double angle_deg, hal::Error error) noexcept {
  fail(stage, view, angle_deg, error);
  if (turntable.status().state == hal::TurntableState::fault) {
    const std::string_view detail = turntable.fault_detail();
    AcquisitionFailure& f = *failure_;
    f.detail_size = std::min(detail.size(), f.detail.size());
    std::copy_n(detail.data(), f.detail_size, f.detail.data());
  }
  return false;
}

bool Acquisition::ask(const AcquisitionDevices& d, VisitPhase phase, int view,
                      double angle_deg) const {
  return !d.progress || d.progress(VisitProgress{phase, view, settings_.views, angle_deg});
}

hal::Result<void> Acquisition::wait_idle(const AcquisitionDevices& d, VisitPhase phase, int view,
                                         double angle_deg, std::uint64_t timeout_ns) {
  const auto keep_waiting = [&] { return ask(d, phase, view, angle_deg); };
  auto idle = hal::wait_until_idle(d.turntable, d.clock, timeout_ns, settings_.poll_period_ns,
                                   keep_waiting);
  // Stopped on request: the table stops where it is (its position stays known).
  if (!idle && idle.error() == hal::Error::cancelled) (void)d.turntable.stop();
  return idle;
}

bool Acquisition::run(const AcquisitionDevices& d, ViewCallback on_view) {
  acquired_ = 0;
  failure_.reset();
  odometry_failures_ = 0;
  camera_counters_ = {};
  home_ns_ = 0;
  const hal::Clock& timing = d.timing_clock != nullptr ? *d.timing_clock : d.clock;
  const std::uint64_t home_start = timing.now_ns();
  if (!ask(d, VisitPhase::home, -1, 0.0)) {
    return fail(AcquisitionStage::home, -1, 0.0, hal::Error::cancelled);
  }
  if (auto homed = d.turntable.home(); !homed) {
    return fail_turntable(d.turntable, AcquisitionStage::home, -1, 0.0, homed.error());
  }
  if (auto idle = wait_idle(d, VisitPhase::home, -1, 0.0, settings_.home_timeout_ns); !idle) {
    return fail_turntable(d.turntable, AcquisitionStage::home, -1, 0.0, idle.error());
  }
  home_ns_ = timing.now_ns() - home_start;
  homed_deg_ = d.turntable.status().position_deg;
  if (auto started = d.camera.start(); !started) {
    return fail(AcquisitionStage::camera_start, -1, 0.0, started.error());
  }
  const bool complete = acquire_views(d, timing, on_view);
  camera_counters_ = d.camera.counters();
  (void)d.camera.stop();
  return complete;
}

bool Acquisition::acquire_views(const AcquisitionDevices& d, const hal::Clock& timing,
                                ViewCallback on_view) {
  // From here to the probe's end: no allocation (storage was made by the constructor).
  if (g_probe.begin != nullptr) g_probe.begin(g_probe.context);
  bool complete = true;
  for (int v = 0; v < settings_.views; ++v) {
    const std::uint64_t start_ns = timing.now_ns();
    const double angle = settings_.step_angle_deg * static_cast<double>(v);
    AcquiredView& view = records_[static_cast<std::size_t>(v)];
    // A move unless the table already stands on the view (view 0 right after homing).
    if (v > 0 || std::fabs(d.turntable.status().position_deg - angle) > 1e-9) {
      if (auto moved = d.turntable.move_to(angle); !moved) {
        complete = fail_turntable(d.turntable, AcquisitionStage::move, v, angle, moved.error());
        break;
      }
      if (auto idle = wait_idle(d, VisitPhase::move, v, angle, settings_.move_timeout_ns); !idle) {
        complete = fail_turntable(d.turntable, AcquisitionStage::move, v, angle, idle.error());
        break;
      }
    }
    if (!ask(d, VisitPhase::capture, v, angle)) {
      complete = fail(AcquisitionStage::capture, v, angle, hal::Error::cancelled);
      break;
    }
    const auto frame = d.camera.capture(view.left, view.right, settings_.capture_timeout_ns);
    if (!frame) {
      complete = fail(AcquisitionStage::capture, v, angle, frame.error());
      break;
    }
    view.index = v;
    view.commanded_deg = angle;
    view.reported_deg = d.turntable.status().position_deg;
    view.frame = *frame;
    if (d.odometry != nullptr) {
      view.odometry = d.odometry->read();
      if (!*view.odometry) ++odometry_failures_;
    } else {
      view.odometry.reset();
    }
    view.acquire_ns = timing.now_ns() - start_ns + (v == 0 ? home_ns_ : 0);
    ++acquired_;
    if (!ask(d, VisitPhase::processing, v, angle)) {
      complete = fail(AcquisitionStage::view_callback, v, angle, hal::Error::cancelled);
      break;
    }
    if (on_view && !on_view(view)) {
      complete = fail(AcquisitionStage::view_callback, v, angle, hal::Error::fault);
      break;
    }
  }
  if (g_probe.end != nullptr) g_probe.end(g_probe.context, static_cast<int>(acquired_));
  return complete;
}

}  // namespace marvel::firmware
