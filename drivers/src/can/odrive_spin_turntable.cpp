// The drive base as a turntable: spin-in-place rate control from the odometry's heading.
#include "marvel/drivers/can/odrive_spin_turntable.hpp"
#include "marvel/hal/clock.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numbers>

namespace marvel::drivers::can {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

bool positive_finite(double v) noexcept { return std::isfinite(v) && v > 0.0; }

/// What an odometry error ends a move with (the HAL turntable's fault errors).
hal::Error move_error_of(hal::Error odometry_error) noexcept {
  switch (odometry_error) {
    case hal::Error::timeout:
    case hal::Error::io_error: return odometry_error;
    default: return hal::Error::fault;
  }
}

/// Milliseconds of a duration, for fault details (integers: no floating-point formatting).
unsigned long long to_ms(std::uint64_t ns) noexcept { return ns / 1'000'000ULL; }
unsigned long long seconds_to_ms(double s) noexcept { return to_ms(hal::seconds_to_ns(s)); }

/// The ODrive AxisState names (ODrive 0.5/0.6 enums), for fault details.
const char* axis_state_name(std::uint8_t state) noexcept {
  switch (state) {
    case 0: return "undefined";
    case 1: return "idle";
    case 2: return "startup_sequence";
    case 3: return "full_calibration_sequence";
    case 4: return "motor_calibration";
    case 6: return "encoder_index_search";
    case 7: return "encoder_offset_calibration";
    case 8: return "closed_loop_control";
    case 9: return "lockin_spin";
    case 10: return "encoder_dir_find";
    case 11: return "homing";
    case 12: return "encoder_hall_polarity_calibration";
    case 13: return "encoder_hall_phase_calibration";
    default: return "unknown";
  }
}

}  // namespace

std::string_view OdriveSpinTurntableConfig::invalid_field() const noexcept {
  if (const std::string_view bad = base.invalid_field(); !bad.empty()) return bad;
  if (!positive_finite(spin_rate_deg_per_s) || spin_rate_deg_per_s > 360.0) {
    return "spin_rate_deg_per_s";
  }
  if (!positive_finite(tolerance_deg) || tolerance_deg > 10.0) return "tolerance_deg";
  if (!positive_finite(stop_fraction) || stop_fraction > 1.0) return "stop_fraction";
  if (!std::isfinite(slowdown_band_deg) || slowdown_band_deg < tolerance_deg ||
      slowdown_band_deg > 180.0) {
    return "slowdown_band_deg";
  }
  if (!positive_finite(min_rate_deg_per_s) || min_rate_deg_per_s > spin_rate_deg_per_s) {
    return "min_rate_deg_per_s";
  }
  if (!std::isfinite(settle_s) || settle_s < 0.0 || settle_s > 10.0) return "settle_s";
  if (!positive_finite(move_timeout_s) || move_timeout_s > 3600.0) return "move_timeout_s";
  if (!positive_finite(home_timeout_s) || home_timeout_s > 3600.0) return "home_timeout_s";
  if (!positive_finite(command_period_s) || command_period_s > 1.0) return "command_period_s";
  if (direction != 1 && direction != -1) return "direction";
  if (!std::isfinite(heartbeat_timeout_s) || heartbeat_timeout_s < 0.0 ||
      heartbeat_timeout_s > 60.0) {
    return "heartbeat_timeout_s";
  }
  if (!std::isfinite(closed_loop_grace_s) || closed_loop_grace_s < 0.0 ||
      closed_loop_grace_s > 60.0) {
    return "closed_loop_grace_s";
  }
  return {};
}

SpinWheelVelocities spin_wheel_velocities(const OdriveOdometryConfig& base,
                                          double rate_rad_per_s) noexcept {
  const double surface_m_per_s = rate_rad_per_s * base.wheel_base_m / 2.0;
  const double turns_per_s = surface_m_per_s / (2.0 * std::numbers::pi * base.wheel_radius_m);
  return {-turns_per_s * base.left_sign, turns_per_s * base.right_sign};
}

OdriveSpinTurntable::OdriveSpinTurntable(CanRouter& router, hal::Odometry& odometry,
                                         const OdriveSpinTurntableConfig& config) noexcept
    : router_(router), odometry_(odometry), config_(config) {}

OdriveSpinTurntable::~OdriveSpinTurntable() {
  router_.detach(*this);
  if (sent_rate_deg_ != 0.0) {
    for (const std::uint8_t node : {config_.base.left_node, config_.base.right_node}) {
      [[maybe_unused]] auto sent = router_.bus().send(odrive::encode_set_input_vel(node, {}));
    }
  }
}

hal::Result<std::unique_ptr<OdriveSpinTurntable>> OdriveSpinTurntable::open(
    CanRouter& router, hal::Odometry& odometry, const OdriveSpinTurntableConfig& config) {
  if (!config.invalid_field().empty()) return std::unexpected(hal::Error::invalid_argument);
  std::unique_ptr<OdriveSpinTurntable> turntable(new OdriveSpinTurntable(router, odometry, config));
  for (const std::uint8_t node : {config.base.left_node, config.base.right_node}) {
    const CanFilter heartbeat{odrive::arbitration_id(node, odrive::kHeartbeat), 0x7FF, false};
    if (auto attached = router.attach(heartbeat, *turntable); !attached) {
      return std::unexpected(attached.error());
    }
  }
  return turntable;
}

void OdriveSpinTurntable::on_frame(const CanFrame& frame, std::uint64_t now_ns) noexcept {
  const std::uint8_t node = odrive::node_of(frame.id);
  const int w = node == config_.base.left_node ? 0 : node == config_.base.right_node ? 1 : -1;
  if (w < 0 || frame.remote || odrive::command_of(frame.id) != odrive::kHeartbeat) return;
  const auto hb = odrive::decode_heartbeat(frame);
  if (!hb) {
    ++counters_.malformed_heartbeats;
    return;
  }
  wheels_[w].heartbeat = *hb;
  wheels_[w].last_ns = now_ns;
  wheels_[w].seen = true;
  ++counters_.heartbeats;
}

hal::Result<void> OdriveSpinTurntable::check_heartbeats(std::uint64_t now_ns) noexcept {
  const bool grace_over =
      now_ns >= closed_loop_since_ns_ &&
      now_ns - closed_loop_since_ns_ > hal::seconds_to_ns(config_.closed_loop_grace_s);
  const std::uint64_t timeout_ns = hal::seconds_to_ns(config_.heartbeat_timeout_s);
  for (int w = 0; w < 2; ++w) {
    const HeartbeatWatch& wheel = wheels_[w];
    const char* side = w == 0 ? "left" : "right";
    const unsigned node = w == 0 ? config_.base.left_node : config_.base.right_node;
    if (wheel.seen && wheel.heartbeat.axis_error != 0) {
      ++counters_.axis_faults;
      fail(hal::Error::fault, "%s wheel (node %u): axis_error 0x%08lx", side, node,
           static_cast<unsigned long>(wheel.heartbeat.axis_error));
      return std::unexpected(hal::Error::fault);
    }
    // Silence: from the later of the newest heartbeat and the start of the operation.
    const std::uint64_t since =
        wheel.seen ? std::max(wheel.last_ns, watch_since_ns_) : watch_since_ns_;
    if (timeout_ns > 0 && now_ns > since && now_ns - since > timeout_ns) {
      ++counters_.heartbeat_timeouts;
      fail(hal::Error::timeout,
           "%s wheel (node %u): no heartbeat for %llu ms (heartbeat_timeout_s %llu ms)", side, node,
           to_ms(now_ns - since), to_ms(timeout_ns));
      return std::unexpected(hal::Error::timeout);
    }
    // Only a heartbeat received after the request can say whether the request took effect.
    if (grace_over && wheel.seen && wheel.last_ns > closed_loop_since_ns_ &&
        wheel.heartbeat.axis_state != odrive::kAxisStateClosedLoop) {
      ++counters_.axis_faults;
      fail(hal::Error::fault,
           "%s wheel (node %u): axis_state %u (%s), not closed_loop_control (8) %llu ms after "
           "the closed-loop request",
           side, node, static_cast<unsigned>(wheel.heartbeat.axis_state),
           axis_state_name(wheel.heartbeat.axis_state), to_ms(now_ns - closed_loop_since_ns_));
      return std::unexpected(hal::Error::fault);
    }
  }
  return {};
}

hal::Result<void> OdriveSpinTurntable::send(const CanFrame& frame) {
  if (auto sent = router_.bus().send(frame); !sent) {
    ++counters_.send_failures;
    return std::unexpected(hal::Error::io_error);
  }
  ++counters_.commands_sent;
  return {};
}

hal::Result<void> OdriveSpinTurntable::command_rate(double rate_deg, std::uint64_t now_ns,
                                                    bool at_once) {
  const bool stopping = rate_deg == 0.0 && sent_rate_deg_ != 0.0;
  if (!at_once && !stopping && sent_any_ && now_ns < next_command_ns_) return {};
  const SpinWheelVelocities v = spin_wheel_velocities(config_.base, rate_deg / kDegPerRad);
  // Both axes even when the first send fails: a stop must reach every wheel it can.
  const auto left = send(odrive::encode_set_input_vel(
      config_.base.left_node, {static_cast<float>(v.left_turns_per_s), 0.0F}));
  const auto right = send(odrive::encode_set_input_vel(
      config_.base.right_node, {static_cast<float>(v.right_turns_per_s), 0.0F}));
  sent_any_ = true;
  sent_rate_deg_ = rate_deg;
  next_command_ns_ = now_ns + hal::seconds_to_ns(config_.command_period_s);
  if (!left) return left;
  return right;
}

void OdriveSpinTurntable::fail(hal::Error error, const char* format, ...) noexcept {
  [[maybe_unused]] auto stopped = command_rate(0.0, 0, true);
  state_ = hal::TurntableState::fault;
  phase_ = Phase::none;
  fault_ = error;
  std::va_list args;
  va_start(args, format);
  const int written = std::vsnprintf(fault_detail_, sizeof fault_detail_, format, args);
  va_end(args);
  fault_detail_size_ =
      written < 0 ? 0 : std::min(static_cast<std::size_t>(written), sizeof fault_detail_ - 1);
}

hal::Result<void> OdriveSpinTurntable::read_heading() {
  const auto sample = odometry_.read();
  if (!sample) return std::unexpected(sample.error());
  const double theta = sample->pose.theta_rad;
  if (!have_heading_) {
    heading_deg_ = theta * kDegPerRad;
  } else {
    heading_deg_ += std::remainder(theta - last_theta_rad_, 2.0 * std::numbers::pi) * kDegPerRad;
  }
  last_theta_rad_ = theta;
  have_heading_ = true;
  if (homed_) position_deg_ = hal::wrap_degrees(heading_deg_ - home_heading_deg_);
  return {};
}

double OdriveSpinTurntable::travelled_deg() const noexcept {
  return config_.direction * (heading_deg_ - start_heading_deg_);
}

hal::Result<void> OdriveSpinTurntable::home() {
  if (state_ == hal::TurntableState::moving || state_ == hal::TurntableState::homing) {
    return std::unexpected(hal::Error::busy);
  }
  for (const std::uint8_t node : {config_.base.left_node, config_.base.right_node}) {
    if (auto sent = send(odrive::encode_set_axis_state(node, odrive::kAxisStateClosedLoop));
        !sent) {
      return sent;
    }
  }
  if (auto zero = command_rate(0.0, 0, true); !zero) return zero;
  homed_ = false;
  state_ = hal::TurntableState::homing;
  phase_ = Phase::none;
  deadline_armed_ = false;
  target_deg_ = 0.0;
  return {};
}

hal::Result<void> OdriveSpinTurntable::move_to(double angle_deg) {
  if (!std::isfinite(angle_deg)) return std::unexpected(hal::Error::invalid_argument);
  if (state_ == hal::TurntableState::unhomed || state_ == hal::TurntableState::fault) {
    return std::unexpected(hal::Error::not_ready);
  }
  if (state_ != hal::TurntableState::idle) return std::unexpected(hal::Error::busy);
  const double target = hal::wrap_degrees(angle_deg);
  // Travel along the board's direction; a target behind by less than the tolerance is a small
  // correction backwards, not a full turn.
  const double ahead = hal::wrap_degrees(config_.direction * (target - position_deg_));
  goal_deg_ = ahead > 360.0 - config_.tolerance_deg ? ahead - 360.0 : ahead;
  start_heading_deg_ = heading_deg_;
  target_deg_ = target;
  overshot_ = false;
  deadline_armed_ = false;
  state_ = hal::TurntableState::moving;
  phase_ = Phase::turning;
  return {};
}

hal::Result<void> OdriveSpinTurntable::stop() {
  const auto stopped = command_rate(0.0, 0, true);
  if (state_ == hal::TurntableState::moving || state_ == hal::TurntableState::homing) {
    state_ = homed_ ? hal::TurntableState::idle : hal::TurntableState::unhomed;
    phase_ = Phase::none;
  }
  if (!stopped) {
    fail(stopped.error(), "stop: Set_Input_Vel (zero velocity) could not be sent");
    return stopped;
  }
  return {};
}

hal::Result<void> OdriveSpinTurntable::service(std::uint64_t now_ns) {
  const bool running =
      state_ == hal::TurntableState::moving || state_ == hal::TurntableState::homing;
  if (running) {
    const CanBusState bus = router_.bus().state();
    if (bus == CanBusState::bus_off || bus == CanBusState::closed) {
      const hal::Error error = bus == CanBusState::bus_off ? hal::Error::fault : hal::Error::closed;
      fail(error, "CAN bus %s", bus == CanBusState::bus_off ? "bus-off" : "closed");
      return std::unexpected(error);
    }
    if (!deadline_armed_) {
      const double timeout_s =
          state_ == hal::TurntableState::homing ? config_.home_timeout_s : config_.move_timeout_s;
      deadline_ns_ = now_ns + hal::seconds_to_ns(timeout_s);
      deadline_armed_ = true;
      next_command_ns_ = now_ns;  // the first rate goes out at this service
      watch_since_ns_ = now_ns;
      if (state_ == hal::TurntableState::homing) closed_loop_since_ns_ = now_ns;
    }
  }
  switch (state_) {
    case hal::TurntableState::idle: (void)read_heading(); return {};
    case hal::TurntableState::homing: {
      const bool heading = read_heading().has_value();  // pumps the router: heartbeats too
      if (auto watched = check_heartbeats(now_ns); !watched) return watched;
      if (heading) {
        home_heading_deg_ = heading_deg_;
        position_deg_ = 0.0;
        homed_ = true;
        state_ = hal::TurntableState::idle;
        return {};
      }
      if (now_ns >= deadline_ns_) {
        ++counters_.timeouts;
        fail(hal::Error::timeout, "home: no odometry heading within home_timeout_s (%llu ms)",
             seconds_to_ms(config_.home_timeout_s));
        return std::unexpected(hal::Error::timeout);
      }
      return {};
    }
    case hal::TurntableState::moving: return service_move(now_ns);
    default: return {};
  }
}

hal::Result<void> OdriveSpinTurntable::service_move(std::uint64_t now_ns) {
  const auto heading = read_heading();  // pumps the router: heartbeats too
  if (auto watched = check_heartbeats(now_ns); !watched) return watched;
  if (!heading) {
    ++counters_.odometry_faults;
    const hal::Error error = move_error_of(heading.error());
    fail(error, "move: odometry read failed: %.*s",
         static_cast<int>(hal::to_string(heading.error()).size()),
         hal::to_string(heading.error()).data());
    return std::unexpected(error);
  }
  if (now_ns >= deadline_ns_) {
    ++counters_.timeouts;
    fail(hal::Error::timeout, "move: not done within move_timeout_s (%llu ms)",
         seconds_to_ms(config_.move_timeout_s));
    return std::unexpected(hal::Error::timeout);
  }
  const double remaining = goal_deg_ - travelled_deg();
  if (remaining < -config_.tolerance_deg && !overshot_) {
    overshot_ = true;
    ++counters_.overshoots;
  }
  const double magnitude = std::fabs(remaining);
  double rate = 0.0;
  if (phase_ == Phase::turning) {
    if (magnitude <= config_.stop_fraction * config_.tolerance_deg) {
      phase_ = Phase::settling;
      settle_end_ns_ = now_ns + hal::seconds_to_ns(config_.settle_s);
    } else {
      const double speed =
          std::clamp(config_.spin_rate_deg_per_s * magnitude / config_.slowdown_band_deg,
                     config_.min_rate_deg_per_s, config_.spin_rate_deg_per_s);
      rate = config_.direction * std::copysign(speed, remaining);
    }
  }
  if (auto sent = command_rate(rate, now_ns); !sent) {
    fail(hal::Error::io_error, "move: Set_Input_Vel could not be sent");
    return std::unexpected(hal::Error::io_error);
  }
  if (phase_ == Phase::settling && now_ns >= settle_end_ns_) {
    if (magnitude <= config_.tolerance_deg) {
      ++counters_.moves;
      phase_ = Phase::none;
      state_ = hal::TurntableState::idle;
    } else {
      phase_ = Phase::turning;  // drifted out while settling: turn on
    }
  }
  return {};
}

hal::TurntableStatus OdriveSpinTurntable::status() const noexcept {
  hal::TurntableStatus s;
  s.state = state_;
  s.position_deg = position_deg_;
  s.target_deg = target_deg_;
  s.last_fault = fault_;
  return s;
}

}  // namespace marvel::drivers::can
