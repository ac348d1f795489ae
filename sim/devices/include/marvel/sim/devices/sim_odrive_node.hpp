// A simulated ODrive axis on a CAN bus (CAN Simple): cyclic encoder estimates and heartbeats.
#pragma once

#include <cstdint>

#include "marvel/drivers/can/can_bus.hpp"
#include "marvel/drivers/can/odrive_protocol.hpp"
#include "marvel/sim/devices/sim_device_clock.hpp"

namespace marvel::sim::devices {

struct SimOdriveNodeConfig {
  std::uint8_t node_id = 0;
  std::uint64_t encoder_period_ns = 10'000'000;     ///< Cyclic Get_Encoder_Estimates (0 = off).
  std::uint64_t heartbeat_period_ns = 100'000'000;  ///< Cyclic Heartbeat (0 = off).
  double start_pos_turns = 0.0;
};

/// An axis turning at a set velocity. Sends estimates and heartbeats (axis_error, axis_state) on
/// the time service() is given, answers RTR requests for them, obeys Set_Input_Vel (0x00D) and
/// Set_Axis_State (0x007, after set_state_request_delay_ns). It starts in closed-loop control
/// (axis_state 8) and moves only in closed loop: in any other state the position holds.
/// Takes any CanBus. No allocation.
class SimOdriveNode final : public SimDevice {
 public:
  SimOdriveNode(drivers::can::CanBus& bus, const SimOdriveNodeConfig& config) noexcept;

  void service(std::uint64_t now_ns) override;

  void set_velocity(double turns_per_s) noexcept { velocity_ = turns_per_s; }
  /// The axis_error its heartbeats report (the axis keeps its state: combine with
  /// set_axis_state to model an ODrive that disarms on the error).
  void set_axis_error(std::uint32_t error) noexcept { axis_error_ = error; }
  /// The axis state now (e.g. odrive::kAxisStateIdle: dropped out of closed loop); a later
  /// Set_Axis_State request still changes it.
  void set_axis_state(std::uint8_t state) noexcept { axis_state_ = state; }
  /// How long a Set_Axis_State request takes to take effect (0: at once, the default); a
  /// request while one is pending replaces it. UINT64_MAX: requests are never obeyed.
  void set_state_request_delay_ns(std::uint64_t delay_ns) noexcept { state_delay_ns_ = delay_ns; }
  void set_silent(bool on) noexcept { silent_ = on; }  ///< Stops sending anything.
  /// Stops sending heartbeats only (cyclic and RTR answers); estimates go on.
  void set_heartbeat_silent(bool on) noexcept { heartbeat_silent_ = on; }

  [[nodiscard]] std::uint8_t axis_state() const noexcept { return axis_state_; }
  [[nodiscard]] std::uint64_t heartbeats_sent() const noexcept { return heartbeats_sent_; }

  [[nodiscard]] double position_turns() const noexcept { return position_; }
  [[nodiscard]] std::uint64_t frames_sent() const noexcept { return sent_; }

 private:
  void send(const drivers::can::CanFrame& frame) noexcept;

  drivers::can::CanBus& bus_;
  SimOdriveNodeConfig config_;
  double position_;
  double velocity_ = 0.0;
  std::uint32_t axis_error_ = 0;
  std::uint8_t axis_state_ = drivers::odrive::kAxisStateClosedLoop;
  std::uint64_t state_delay_ns_ = 0;
  bool state_pending_ = false;
  std::uint8_t pending_state_ = 0;
  std::uint64_t pending_at_ns_ = 0;
  bool silent_ = false;
  bool heartbeat_silent_ = false;
  std::uint64_t heartbeats_sent_ = 0;
  bool have_time_ = false;
  std::uint64_t last_ns_ = 0;
  std::uint64_t next_encoder_ns_ = 0;
  std::uint64_t next_heartbeat_ns_ = 0;
  std::uint64_t sent_ = 0;
};

}  // namespace marvel::sim::devices
