// Fake HAL devices for tests.
#include "fake_devices.hpp"

#include <cmath>

namespace marvel::fakes {
namespace {
double wrap_deg(double a) {
  double w = std::fmod(a, 360.0);
  if (w < 0) w += 360.0;
  return w >= 360.0 ? 0.0 : w;
}
}  // namespace

hal::Result<void> FakeStereoCamera::start() {
  started_ = true;
  sequence_ = 0;
  next_frame_ns_ = clock_.now_ns() + period_ns_;
  return {};
}

hal::Result<void> FakeStereoCamera::stop() {
  started_ = false;
  return {};
}

hal::Result<hal::StereoFrameInfo> FakeStereoCamera::capture(core::ImageU8 left, core::ImageU8 right,
                                                            std::uint64_t timeout_ns) {
  if (!started_) return std::unexpected(hal::Error::not_ready);
  if (left.size() != size_ || right.size() != size_) {
    return std::unexpected(hal::Error::invalid_argument);
  }
  const std::uint64_t now = clock_.now_ns();
  if (stall_next_ || next_frame_ns_ > now + timeout_ns) {
    stall_next_ = false;
    clock_.sleep_until_ns(now + timeout_ns);
    ++counters_.timeouts;
    return std::unexpected(hal::Error::timeout);
  }
  clock_.sleep_until_ns(next_frame_ns_);
  for (int y = 0; y < size_.height; ++y) {
    for (int x = 0; x < size_.width; ++x) {
      const int xr = x + disparity_px_;
      left(x, y) = static_cast<std::uint8_t>(((x / 8) % 2 == 0) ? 60 : 190);
      right(x, y) = static_cast<std::uint8_t>(((xr / 8) % 2 == 0) ? 60 : 190);
    }
  }
  hal::StereoFrameInfo info{.left_timestamp_ns = next_frame_ns_,
                            .right_timestamp_ns = next_frame_ns_,
                            .sequence = sequence_++,
                            .dropped_before = 0};
  next_frame_ns_ += period_ns_;
  ++counters_.pairs;
  return info;
}

hal::Result<void> FakeTurntable::home() {
  if (state_ == hal::TurntableState::moving) return std::unexpected(hal::Error::busy);
  state_ = hal::TurntableState::homing;
  target_deg_ = 0.0;
  have_last_ = false;
  return {};
}

hal::Result<void> FakeTurntable::move_to(double angle_deg) {
  if (!std::isfinite(angle_deg)) return std::unexpected(hal::Error::invalid_argument);
  if (!homed_ || state_ == hal::TurntableState::fault)
    return std::unexpected(hal::Error::not_ready);
  if (state_ == hal::TurntableState::moving || state_ == hal::TurntableState::homing) {
    return std::unexpected(hal::Error::busy);
  }
  target_deg_ = wrap_deg(angle_deg);
  state_ = hal::TurntableState::moving;
  have_last_ = false;
  return {};
}

hal::Result<void> FakeTurntable::stop() {
  if (state_ == hal::TurntableState::moving) state_ = hal::TurntableState::idle;
  if (state_ == hal::TurntableState::homing) state_ = hal::TurntableState::unhomed;
  return {};
}

hal::Result<void> FakeTurntable::service(std::uint64_t now_ns) {
  if (state_ != hal::TurntableState::moving && state_ != hal::TurntableState::homing) return {};
  if (!have_last_) {
    have_last_ = true;
    last_ns_ = now_ns;
    op_start_ns_ = now_ns;
    return {};
  }
  const double dt_s = static_cast<double>(now_ns - last_ns_) * 1e-9;
  last_ns_ = now_ns;
  if (state_ == hal::TurntableState::homing && home_switch_broken_) {
    position_deg_ = wrap_deg(position_deg_ + speed_deg_per_s_ * dt_s);
    if (now_ns - op_start_ns_ > home_timeout_ns_) {
      state_ = hal::TurntableState::fault;
      fault_ = hal::Error::timeout;
      return std::unexpected(fault_);
    }
    return {};
  }
  // Turn the short way towards the target.
  double delta = std::remainder(target_deg_ - position_deg_, 360.0);
  const double step = speed_deg_per_s_ * dt_s;
  if (std::fabs(delta) <= step) {
    position_deg_ = target_deg_;
    if (state_ == hal::TurntableState::homing) homed_ = true;
    state_ = hal::TurntableState::idle;
  } else {
    position_deg_ = wrap_deg(position_deg_ + (delta > 0 ? step : -step));
  }
  return {};
}

hal::TurntableStatus FakeTurntable::status() const noexcept {
  return {.state = state_,
          .position_deg = position_deg_,
          .target_deg = target_deg_,
          .last_fault = fault_};
}

void FakeOdometry::step() noexcept {
  const double c = std::cos(pose_.theta_rad), s = std::sin(pose_.theta_rad);
  pose_.x_m += c * forward_m_;
  pose_.y_m += s * forward_m_;
  pose_.theta_rad += turn_rad_;
  now_ns_ += step_ns_;
  any_data_ = true;
}

hal::Result<hal::OdometrySample> FakeOdometry::read() {
  if (!any_data_) return std::unexpected(hal::Error::not_ready);
  const double dx = pose_.x_m - last_read_pose_.x_m, dy = pose_.y_m - last_read_pose_.y_m;
  const double c = std::cos(last_read_pose_.theta_rad), s = std::sin(last_read_pose_.theta_rad);
  hal::OdometrySample sample{
      .pose = pose_,
      .increment = {.x_m = c * dx + s * dy,
                    .y_m = -s * dx + c * dy,
                    .theta_rad = pose_.theta_rad - last_read_pose_.theta_rad},
      .timestamp_ns = now_ns_};
  last_read_pose_ = pose_;
  return sample;
}

hal::Result<void> FakeOdometry::reset() {
  pose_ = {};
  last_read_pose_ = {};
  return {};
}

}  // namespace marvel::fakes
