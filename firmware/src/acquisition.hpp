// One 360-degree acquisition (thesis 2.3.5): home, visit the views, capture a stereo pair at
// each. The routine shared by `marvel --acquire` and the mission; its view loop allocates nothing.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "marvel/core/image.hpp"
#include "marvel/hal/clock.hpp"
#include "marvel/hal/function_ref.hpp"
#include "marvel/hal/odometry.hpp"
#include "marvel/hal/stereo_camera.hpp"
#include "marvel/hal/turntable.hpp"

namespace marvel::firmware {

/// What a running visit is doing: the acquisition's phases, then the mission's.
enum class VisitPhase : std::uint8_t {
  home,         ///< Homing the turntable.
  move,         ///< Moving to a view.
  capture,      ///< Capturing a view's pair.
  processing,   ///< A view's matching, vertical edges and assembly.
  floor_grid,   ///< The data set from all views.
  recognition,  ///< Recognition against the candidate models.
};
[[nodiscard]] std::string_view to_string(VisitPhase phase) noexcept;

/// Where a running visit is, for a progress check.
struct VisitProgress {
  VisitPhase phase = VisitPhase::home;
  int view = -1;           ///< The view (from 0); -1 before the views, the last after them.
  int views = 0;           ///< Views of the visit.
  double angle_deg = 0.0;  ///< The view's commanded angle.
};

/// Called while a visit runs: at every turntable poll (homing and moves), before each capture,
/// before each view's processing, and by the mission before its floor grid and recognition.
/// Returning false stops the visit there (Error::cancelled; the turntable is stopped). Called
/// inside the view loop: it must not allocate. A non-owning reference (hal::FunctionRef).
using ProgressCheck = hal::FunctionRef<bool(const VisitProgress&)>;

/// The devices of one acquisition. `clock` paces the devices (turntable service, waits);
/// `timing_clock` measures the view times (null: `clock`).
struct AcquisitionDevices {
  hal::StereoCamera& camera;
  hal::Turntable& turntable;
  hal::Odometry* odometry = nullptr;  ///< Optional: read at every view when present.
  hal::Clock& clock;
  const hal::Clock* timing_clock = nullptr;
  ProgressCheck progress{};  ///< Optional: asked at every step whether to go on.
};

/// What one acquisition does. Angles in degrees; times in nanoseconds.
struct AcquisitionSettings {
  int views = 8;  ///< Views step_angle_deg apart from 0, 1..kMaxViews.
  double step_angle_deg = 45.0;
  std::uint64_t home_timeout_ns = 60'000'000'000;
  std::uint64_t move_timeout_ns = 30'000'000'000;
  std::uint64_t capture_timeout_ns = 5'000'000'000;  ///< One pair.
  std::uint64_t poll_period_ns = 1'000'000;          ///< Turntable service period.
};

inline constexpr int kMaxViews = 360;

/// One acquired view. `left`/`right` view the acquisition's own buffers (valid while the
/// Acquisition lives and until its next run()).
struct AcquiredView {
  int index = 0;
  double commanded_deg = 0.0;
  double reported_deg = 0.0;  ///< The turntable's position after the capture.
  hal::StereoFrameInfo frame{};
  /// The odometry reading at the view: nullopt without odometry; an error value when the read
  /// failed (recorded, not fatal: the acquisition does not need it).
  std::optional<hal::Result<hal::OdometrySample>> odometry;
  /// Move, wait and capture of this view on the timing clock; view 0 includes the homing.
  std::uint64_t acquire_ns = 0;
  core::ImageU8 left;
  core::ImageU8 right;
};

/// Where an acquisition stopped.
enum class AcquisitionStage : std::uint8_t {
  home,           ///< Homing the turntable.
  camera_start,   ///< Starting the camera stream.
  move,           ///< Moving to a view (command or wait).
  capture,        ///< Capturing the pair of a view.
  view_callback,  ///< The caller's per-view callback asked to stop (its own error).
};
[[nodiscard]] std::string_view to_string(AcquisitionStage stage) noexcept;

/// A failed acquisition: plain data, set inside the loop without allocating. One stopped by its
/// progress check failed at the stage it was in, with Error::cancelled.
struct AcquisitionFailure {
  AcquisitionStage stage = AcquisitionStage::home;
  int view = -1;  ///< -1 before the views (home, camera start).
  double angle_deg = 0.0;
  hal::Error error = hal::Error::io_error;
  /// The turntable's fault_detail() when it failed the home or move in its fault state (a
  /// fixed copy: set inside the loop); empty otherwise.
  std::array<char, 128> detail{};
  std::size_t detail_size = 0;
  /// "home: timeout", "view 3 (135 deg): capture: timeout", "view 2 (90 deg): move: fault
  /// (left wheel (node 3): axis_error 0x00000040)". Allocates: after the loop only.
  [[nodiscard]] std::string describe() const;
  /// Where it stopped: "home", "view 3 (135 deg): capture".
  [[nodiscard]] std::string where() const;
};

/// Called after each view is captured (inside the loop: must not allocate on its success
/// path). Returns false to stop the acquisition (AcquisitionStage::view_callback). A
/// non-owning reference to a callable `bool(const AcquiredView&)`, which must outlive it.
using ViewCallback = hal::FunctionRef<bool(const AcquiredView&)>;

/// Hooks at the start and end of the view loop of every acquisition (after the turntable was
/// homed and the camera started; at its end, before any error text is composed). For tests and
/// instrumented builds (e.g. an allocation guard); the default does nothing. Called on the
/// thread that runs the acquisition.
struct LoopProbe {
  void (*begin)(void* context) = nullptr;
  void (*end)(void* context, int views_acquired) = nullptr;
  void* context = nullptr;
};

/// Installs the probe used by every later acquisition (process-wide; set it before running).
void set_loop_probe(const LoopProbe& probe) noexcept;

/// An acquisition with its storage: every view's pair and record is allocated by the
/// constructor, so run() allocates nothing between homing and the end of the last view.
class Acquisition {
 public:
  /// `settings.views` is clamped to 1..kMaxViews; `image` is the camera's processing size.
  Acquisition(const AcquisitionSettings& settings, core::ImageSize image);

  /// Homes the turntable, starts the camera, then for each view: moves (unless the table
  /// already stands there), waits until idle, captures the pair into the view's buffers,
  /// reads odometry, calls `on_view`. Stops at the first failure. The camera is stopped at the
  /// end. Returns true when every view was acquired; failure() says why not.
  bool run(const AcquisitionDevices& devices, ViewCallback on_view = {});

  [[nodiscard]] const AcquisitionSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] core::ImageSize image_size() const noexcept { return image_; }
  /// The views acquired by the last run(), in order.
  [[nodiscard]] std::span<const AcquiredView> views() const noexcept {
    return {records_.data(), acquired_};
  }
  [[nodiscard]] const std::optional<AcquisitionFailure>& failure() const noexcept {
    return failure_;
  }
  /// Where homing left the table, and how long it took (timing clock).
  [[nodiscard]] double homed_deg() const noexcept { return homed_deg_; }
  [[nodiscard]] std::uint64_t home_ns() const noexcept { return home_ns_; }
  /// The camera's counters at the end of the last run().
  [[nodiscard]] const hal::StereoCameraCounters& camera_counters() const noexcept {
    return camera_counters_;
  }
  /// Views whose odometry read failed in the last run().
  [[nodiscard]] int odometry_failures() const noexcept { return odometry_failures_; }

 private:
  bool fail(AcquisitionStage stage, int view, double angle_deg, hal::Error error) noexcept;
  /// fail() for the turntable's home or move, with its fault detail when it is in fault.
  bool fail_turntable(const hal::Turntable& turntable, AcquisitionStage stage, int view,
                      double angle_deg, hal::Error error) noexcept;
  /// The progress check's answer (true without one).
  [[nodiscard]] bool ask(const AcquisitionDevices& d, VisitPhase phase, int view,
                         double angle_deg) const;
  /// Waits for the turntable, asking the progress check at every poll; stops the table when
  /// the check says stop.
  hal::Result<void> wait_idle(const AcquisitionDevices& d, VisitPhase phase, int view,
                              double angle_deg, std::uint64_t timeout_ns);
  bool acquire_views(const AcquisitionDevices& devices, const hal::Clock& timing,
                     ViewCallback on_view);

  AcquisitionSettings settings_;
  core::ImageSize image_;
  std::vector<std::uint8_t> pixels_;   ///< views x 2 images, allocated once.
  std::vector<AcquiredView> records_;  ///< views records, allocated once.
  std::size_t acquired_ = 0;
  std::optional<AcquisitionFailure> failure_;
  double homed_deg_ = 0.0;
  std::uint64_t home_ns_ = 0;
  hal::StereoCameraCounters camera_counters_{};
  int odometry_failures_ = 0;
};

}  // namespace marvel::firmware
