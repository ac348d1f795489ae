// Fake HAL devices for tests: a synthetic stereo camera, a turntable and a scripted odometry.
#pragma once

#include <cstdint>
#include <vector>

#include "marvel/hal/clock.hpp"
#include "marvel/hal/odometry.hpp"
#include "marvel/hal/stereo_camera.hpp"
#include "marvel/hal/turntable.hpp"

namespace marvel::fakes {

/// Delivers synthetic pairs (a vertical-bar pattern, the right image shifted by
/// `disparity_px`) every `frame_period_ns` of `clock`. capture() sleeps on the clock.
class FakeStereoCamera final : public hal::StereoCamera {
 public:
  FakeStereoCamera(hal::Clock& clock, core::ImageSize size, int disparity_px = 4,
                   std::uint64_t frame_period_ns = 33'333'333)
      : clock_(clock), size_(size), disparity_px_(disparity_px), period_ns_(frame_period_ns) {}

  hal::Result<void> start() override;
  hal::Result<void> stop() override;
  [[nodiscard]] core::ImageSize image_size() const noexcept override { return size_; }
  hal::Result<hal::StereoFrameInfo> capture(core::ImageU8 left, core::ImageU8 right,
                                            std::uint64_t timeout_ns) override;
  [[nodiscard]] hal::StereoCameraCounters counters() const noexcept override { return counters_; }

  /// Makes the next capture() time out (fault injection).
  void stall_next() noexcept { stall_next_ = true; }

 private:
  hal::Clock& clock_;
  core::ImageSize size_;
  int disparity_px_;
  std::uint64_t period_ns_;
  bool started_ = false;
  bool stall_next_ = false;
  std::uint32_t sequence_ = 0;
  std::uint64_t next_frame_ns_ = 0;
  hal::StereoCameraCounters counters_{};
};

/// A turntable that turns at `speed_deg_per_s` on `clock`'s time, homing to 0 from an
/// arbitrary start angle. Can be told to never find home (fault injection).
class FakeTurntable final : public hal::Turntable {
 public:
  FakeTurntable(double speed_deg_per_s, double start_angle_deg,
                std::uint64_t home_timeout_ns = 30'000'000'000)
      : speed_deg_per_s_(speed_deg_per_s),
        position_deg_(start_angle_deg),
        home_timeout_ns_(home_timeout_ns) {}

  hal::Result<void> home() override;
  hal::Result<void> move_to(double angle_deg) override;
  hal::Result<void> stop() override;
  hal::Result<void> service(std::uint64_t now_ns) override;
  [[nodiscard]] hal::TurntableStatus status() const noexcept override;

  void never_find_home() noexcept { home_switch_broken_ = true; }

 private:
  double speed_deg_per_s_;
  double position_deg_;
  double target_deg_ = 0.0;
  std::uint64_t home_timeout_ns_;
  hal::TurntableState state_ = hal::TurntableState::unhomed;
  hal::Error fault_ = hal::Error::fault;
  bool homed_ = false;
  bool home_switch_broken_ = false;
  bool have_last_ = false;
  std::uint64_t last_ns_ = 0;
  std::uint64_t op_start_ns_ = 0;
};

/// Odometry of a base that drives a scripted arc: each step() moves it by
/// (forward_m, turn_rad) in its own frame and advances time by step_ns.
class FakeOdometry final : public hal::Odometry {
 public:
  FakeOdometry(double forward_m, double turn_rad, std::uint64_t step_ns = 10'000'000)
      : forward_m_(forward_m), turn_rad_(turn_rad), step_ns_(step_ns) {}

  void step() noexcept;
  hal::Result<hal::OdometrySample> read() override;
  hal::Result<void> reset() override;

 private:
  double forward_m_;
  double turn_rad_;
  std::uint64_t step_ns_;
  std::uint64_t now_ns_ = 0;
  bool any_data_ = false;
  hal::Pose2 pose_{};
  hal::Pose2 last_read_pose_{};
};

}  // namespace marvel::fakes
