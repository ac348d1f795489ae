// hal::Turntable over an MKS SERVO42D/57D closed-loop stepper drive on CAN.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>

#include "marvel/drivers/can/can_router.hpp"
#include "marvel/drivers/can/mks_protocol.hpp"
#include "marvel/hal/turntable.hpp"

namespace marvel::drivers::can {

/// Which absolute-motion command the driver uses.
enum class MksPositionMode : std::uint8_t {
  pulses,  ///< 0xFE: target in microstep pulses (pulses_per_rev per motor revolution).
  axis,    ///< 0xF5: target in encoder counts (0x4000 per motor revolution).
};

/// Settings of an MKS turntable (board [devices.turntable] kind = "mks-can"). Fits MKS SERVO42D
/// and SERVO57D drives with CAN firmware V1.0.4 or later (0xFE and 0xF7 appeared in V1.0.4),
/// in serial mode (SR_vFOC / SR_CLOSE), with "respond" and "active" enabled (command 0x8C), so
/// moves and homing send their completion replies; and with homing parameters (0x90) set.
struct MksTurntableConfig {
  std::uint16_t node_id = 1;            ///< CAN ID of the drive, 1..0x7FF (key node_id).
  std::uint32_t pulses_per_rev = 3200;  ///< Microstep pulses per motor revolution (200 x mstep).
  double gear_ratio = 1.0;              ///< Motor revolutions per table revolution, > 0.
  std::uint16_t speed_rpm = 100;        ///< Motor speed of moves, 1..3000 rpm (key speed).
  std::uint8_t acceleration = 2;        ///< MKS acceleration code 0..255 (key acceleration).
  double home_timeout_s = 30.0;         ///< Homing must complete within this.
  double move_timeout_s = 20.0;         ///< A move must complete within this.
  double reply_timeout_s = 0.25;        ///< A command must be acknowledged within this.
  double poll_period_s = 0.05;          ///< Position query period while moving.
  MksPositionMode position_mode = MksPositionMode::pulses;

  /// The board key of the first out-of-range field, or empty if valid.
  [[nodiscard]] std::string_view invalid_field() const noexcept;
};

/// Transient faults seen, for telemetry.
struct MksTurntableCounters {
  std::uint64_t commands_sent = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t replies = 0;
  std::uint64_t wrong_length = 0;      ///< Malformed replies: ignored.
  std::uint64_t bad_checksum = 0;      ///< Replies failing the CRC: ignored.
  std::uint64_t unknown_command = 0;   ///< Replies to no command the driver uses: ignored.
  std::uint64_t unexpected_reply = 0;  ///< Well-formed replies out of place: ignored.
  std::uint64_t timeouts = 0;
  std::uint64_t drive_faults = 0;   ///< Fail / end-limit statuses.
  std::uint64_t bus_off = 0;        ///< Bus-off transitions seen (each faults what was running).
  std::uint64_t error_passive = 0;  ///< Error-passive transitions seen (frames still flow).
};

/// The driver state machine. Non-blocking; service() pumps the router and drives timeouts.
/// Bus state: after every pump (its own or another driver's on the same router) the bus's
/// controller state is read; bus-off fails a running home or move with Error::fault at that
/// service() (home() and move_to() refuse with fault while the bus is off), a closed bus with
/// Error::closed; error-passive is counted and the operation goes on (frames still flow).
/// Angles: table degrees = motor revolutions / gear_ratio * 360; positions read back from the
/// drive's encoder (0x31). Moves do not wrap through 360: a target in [0, 360) is reached
/// directly, as the drive's absolute position commands do (cables do not wind up).
class MksTurntable final : public hal::Turntable, private CanFrameSink {
 public:
  /// Validates the config and attaches to the router (filter: the drive's id).
  /// Errors: invalid_argument, the router's attach errors.
  static hal::Result<std::unique_ptr<MksTurntable>> open(CanRouter& router,
                                                         const MksTurntableConfig& config);
  ~MksTurntable() override;
  MksTurntable(const MksTurntable&) = delete;
  MksTurntable& operator=(const MksTurntable&) = delete;

  hal::Result<void> home() override;
  hal::Result<void> move_to(double angle_deg) override;
  hal::Result<void> stop() override;
  hal::Result<void> service(std::uint64_t now_ns) override;
  [[nodiscard]] hal::TurntableStatus status() const noexcept override;

  [[nodiscard]] const MksTurntableCounters& counters() const noexcept { return counters_; }
  /// The bus's controller state as last read (after the newest pump).
  [[nodiscard]] CanBusState bus_state() const noexcept { return router_.bus().state(); }

  /// Pure conversions (exposed for tests): table angle <-> drive units.
  [[nodiscard]] std::int64_t pulses_for(double table_deg) const noexcept;
  [[nodiscard]] std::int64_t axis_for(double table_deg) const noexcept;
  [[nodiscard]] double degrees_for_axis(std::int64_t axis) const noexcept;

 private:
  MksTurntable(CanRouter& router, const MksTurntableConfig& config) noexcept;
  void on_frame(const CanFrame& frame, std::uint64_t now_ns) noexcept override;
  hal::Result<void> send(const CanFrame& frame);
  void fail(hal::Error error) noexcept;
  /// Pumps the router (once more after an error, which a socket reports once before the frames
  /// queued behind it, e.g. the bus-off report before "network down"); then the bus check.
  hal::Result<std::size_t> pump(std::uint64_t now_ns);
  /// Counts state transitions; the error a bus-off (fault) or closed (closed) bus gives.
  std::optional<hal::Error> check_bus() noexcept;
  /// check_bus() for home() and move_to(), after reading what a bus in trouble still queued.
  std::optional<hal::Error> check_bus_before_command() noexcept;
  void handle_reply(const mks::Reply& reply, std::uint64_t now_ns) noexcept;

  enum class Phase : std::uint8_t {
    none,
    awaiting_start,    ///< Command sent, no acknowledgement yet.
    running,           ///< Acknowledged (status 1), waiting for completion.
    reading_position,  ///< Completed; waiting for the final 0x31 reply.
  };

  CanRouter& router_;
  MksTurntableConfig config_;
  hal::TurntableState state_ = hal::TurntableState::unhomed;
  hal::TurntableState operation_ = hal::TurntableState::idle;  ///< homing or moving
  Phase phase_ = Phase::none;
  bool homed_ = false;
  bool fault_pending_ = false;
  hal::Error fault_ = hal::Error::fault;
  double position_deg_ = 0.0;
  double target_deg_ = 0.0;
  bool have_now_ = false;
  std::uint64_t now_ns_ = 0;
  bool deadlines_armed_ = false;
  std::uint64_t op_deadline_ns_ = 0;
  std::uint64_t reply_deadline_ns_ = 0;
  std::uint64_t next_poll_ns_ = 0;
  CanBusState last_bus_state_ = CanBusState::error_active;
  bool pumping_ = false;
  MksTurntableCounters counters_{};
};

}  // namespace marvel::drivers::can
