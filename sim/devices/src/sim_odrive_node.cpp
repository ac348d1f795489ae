// Simulated ODrive axis: cyclic CAN Simple messages, RTR answers, velocity commands.
#include "marvel/sim/devices/sim_odrive_node.hpp"

#include <bit>
#include <cmath>

#include "marvel/drivers/can/odrive_protocol.hpp"

namespace marvel::sim::devices {

namespace odrive = drivers::odrive;
using drivers::can::CanFrame;

SimOdriveNode::SimOdriveNode(drivers::can::CanBus& bus, const SimOdriveNodeConfig& config) noexcept
    : bus_(bus), config_(config), position_(config.start_pos_turns) {
  [[maybe_unused]] auto filtered =
      bus_.add_filter({odrive::arbitration_id(config.node_id, 0), 0x7E0, false});
}

void SimOdriveNode::send(const CanFrame& frame) noexcept {
  if (silent_) return;
  if (bus_.send(frame)) ++sent_;
}

void SimOdriveNode::service(std::uint64_t now_ns) {
  const double dt =
      have_time_ && now_ns > last_ns_ ? static_cast<double>(now_ns - last_ns_) * 1e-9 : 0.0;
  if (!have_time_) {
    next_encoder_ns_ = now_ns;
    next_heartbeat_ns_ = now_ns;
  }
  have_time_ = true;
  last_ns_ = now_ns;
  if (axis_state_ == odrive::kAxisStateClosedLoop) position_ += velocity_ * dt;
  if (state_pending_ && now_ns >= pending_at_ns_) {
    axis_state_ = pending_state_;
    state_pending_ = false;
  }
  const auto estimates = [&] {
    return odrive::encode_encoder_estimates(
        config_.node_id, {static_cast<float>(position_), static_cast<float>(velocity_)});
  };
  const auto heartbeat = [&] {
    return odrive::encode_heartbeat(config_.node_id, {axis_error_, axis_state_, 0, 0});
  };
  const auto send_heartbeat = [&] {
    if (heartbeat_silent_ || silent_) return;
    send(heartbeat());
    ++heartbeats_sent_;
  };
  CanFrame frame;
  for (int i = 0; i < 32; ++i) {
    const auto got = bus_.receive(frame);
    if (!got || !*got) break;
    if (frame.extended || odrive::node_of(frame.id) != config_.node_id) continue;
    const std::uint32_t command = odrive::command_of(frame.id);
    if (frame.remote && command == odrive::kGetEncoderEstimates) send(estimates());
    if (frame.remote && command == odrive::kHeartbeat) send_heartbeat();
    if (!frame.remote && command == odrive::kSetAxisState && frame.dlc >= 4 &&
        state_delay_ns_ != UINT64_MAX) {
      // requested_state u32; the ODrive AxisState values fit a byte.
      pending_state_ = frame.data[0];
      pending_at_ns_ = now_ns + state_delay_ns_;
      state_pending_ = true;
      if (state_delay_ns_ == 0) {
        axis_state_ = pending_state_;
        state_pending_ = false;
      }
    }
    if (!frame.remote && command == odrive::kSetInputVel && frame.dlc >= 4) {
      const std::uint32_t bits =
          std::uint32_t{frame.data[0]} | (std::uint32_t{frame.data[1]} << 8) |
          (std::uint32_t{frame.data[2]} << 16) | (std::uint32_t{frame.data[3]} << 24);
      const float v = std::bit_cast<float>(bits);
      if (std::isfinite(v)) velocity_ = v;
    }
  }
  if (config_.encoder_period_ns > 0 && now_ns >= next_encoder_ns_) {
    next_encoder_ns_ = now_ns + config_.encoder_period_ns;
    send(estimates());
  }
  if (config_.heartbeat_period_ns > 0 && now_ns >= next_heartbeat_ns_) {
    next_heartbeat_ns_ = now_ns + config_.heartbeat_period_ns;
    send_heartbeat();
  }
}

}  // namespace marvel::sim::devices
