// hal::Turntable of a robot turning in place: two ODrive wheel axes spun in opposite directions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>

#include "marvel/drivers/can/can_router.hpp"
#include "marvel/drivers/can/odrive_odometry.hpp"
#include "marvel/drivers/can/odrive_protocol.hpp"
#include "marvel/hal/odometry.hpp"
#include "marvel/hal/turntable.hpp"

namespace marvel::drivers::can {

/// Settings (board [devices.turntable] kind = "odrive-spin"). The drive geometry is not
/// repeated here: `base` is the OdriveOdometryConfig the board's odometry was opened with
/// (nodes, wheel_radius_m, wheel_base_m = track width, left_sign/right_sign).
struct OdriveSpinTurntableConfig {
  OdriveOdometryConfig base{};  ///< The odometry's settings (same bus, same axes).
  /// Turning rate of a move, deg/s, (0, 360]. Board: spin_rate_deg_per_s, absent:
  /// [acquisition] speed_deg_per_s.
  double spin_rate_deg_per_s = 30.0;
  /// A move ends when, after settle_s at zero velocity, the heading is within this of the
  /// target, deg, (0, 10]. Zero velocity is commanded once within stop_fraction x tolerance.
  double tolerance_deg = 0.5;
  double stop_fraction = 0.1;  ///< (0, 1]: where zero velocity is commanded, x tolerance_deg.
  /// Slow-down band, deg, [tolerance_deg, 180]: within it the rate is proportional to the
  /// remaining angle (spin rate x remaining / band), never below min_rate_deg_per_s.
  double slowdown_band_deg = 10.0;
  double min_rate_deg_per_s = 2.0;  ///< (0, spin_rate_deg_per_s]: so the end is not a stall.
  double settle_s = 0.1;            ///< [0, 10]: zero velocity held before the final check.
  double move_timeout_s = 20.0;     ///< (0, 3600]: a move must end within this.
  double home_timeout_s = 5.0;      ///< (0, 3600]: the first good odometry reading, within this.
  /// (0, 1]: Set_Input_Vel is sent at most and at least once per period while moving (also a
  /// keep-alive for an axis watchdog); a stop (zero velocity) is sent at once.
  double command_period_s = 0.02;
  /// +1: moves turn counter-clockwise seen from above (the turntable convention, heading
  /// increasing); -1: clockwise. Board key direction = "ccw" / "cw".
  int direction = 1;
  /// Heartbeat watch (while homing or moving): a wheel without a heartbeat for longer than
  /// this, s, [0, 60], faults (timeout); 0 turns the silence check off (axes whose cyclic
  /// heartbeat is disabled). ODrive sends one every 100 ms by default (heartbeat_rate_ms /
  /// heartbeat_msg_rate_ms), so 0.5 s is five missed heartbeats. Board key
  /// devices.turntable.heartbeat_timeout_s.
  double heartbeat_timeout_s = 0.5;
  /// Time the closed-loop request (Set_Axis_State 8, sent by home()) has to take effect, s,
  /// [0, 60], counted from the first service() after home(); after it, a heartbeat received
  /// after the request whose axis_state is not closed-loop control faults (fault). Enough for
  /// an idle axis to arm; not for a calibration sequence at start-up. Board key
  /// devices.turntable.closed_loop_grace_s.
  double closed_loop_grace_s = 0.5;

  /// The board key of the first out-of-range field (base's keys included), or empty if valid.
  [[nodiscard]] std::string_view invalid_field() const noexcept;
};

/// Axis velocity setpoints of one spin rate (the pure kinematics, exposed for tests).
struct SpinWheelVelocities {
  double left_turns_per_s = 0.0;
  double right_turns_per_s = 0.0;
};

/// For a spin rate `rate_rad_per_s` (counter-clockwise positive): wheel surface speed =
/// rate x wheel_base_m / 2, wheel turns/s = that / (2 pi wheel_radius_m); the left wheel
/// backwards, the right forwards, each times its axis sign (as DiffDriveIntegrator reads them).
[[nodiscard]] SpinWheelVelocities spin_wheel_velocities(const OdriveOdometryConfig& base,
                                                        double rate_rad_per_s) noexcept;

/// Transient faults and events seen, for telemetry.
struct OdriveSpinTurntableCounters {
  std::uint64_t commands_sent = 0;  ///< CAN frames sent (Set_Axis_State, Set_Input_Vel).
  std::uint64_t send_failures = 0;
  std::uint64_t overshoots = 0;       ///< Moves that passed their target by > tolerance_deg.
  std::uint64_t timeouts = 0;         ///< Homes and moves that ran out of time.
  std::uint64_t odometry_faults = 0;  ///< Operations ended by an odometry error.
  std::uint64_t moves = 0;            ///< Moves completed within the tolerance.
  std::uint64_t heartbeats = 0;       ///< Heartbeats of either wheel received and decoded.
  std::uint64_t malformed_heartbeats = 0;
  std::uint64_t axis_faults = 0;         ///< Operations ended by an axis_error or axis_state.
  std::uint64_t heartbeat_timeouts = 0;  ///< Operations ended by a silent wheel.
};

/// The drive base as the turntable (robot-turning mode, thesis 2.3.5). Sends the commands and
/// listens only to the two axes' heartbeats (one route per node on `router`); the heading comes
/// from `odometry` (the board's OdriveOdometry on the same router), whose read() pumps the
/// router. Non-blocking; service() does a bounded step.
///
/// Angles: position_deg = odometry heading - heading at home, degrees CCW, [0, 360).
/// home(): both axes to closed-loop control (Set_Axis_State 8) at zero velocity; the first good
///   odometry reading (within home_timeout_s) is taken as 0 deg (no switch: a drive base has no
///   home) -> idle. Never calls odometry.reset().
/// move_to(a): the target is a modulo 360 in the frame of home. Direction rule: the robot turns
///   the board's direction (CCW by default), never the shorter way, so 18 views at 20 deg keep
///   turning one way; the one exception is a target behind by less than tolerance_deg, which
///   is approached backwards (a correction within the tolerance, not a full turn). A pass beyond
///   the target by more than the tolerance is counted (overshoots) and corrected backwards at the
///   slow-down rates.
/// service(now): reads the heading, commands the rate for the remaining angle (full spin rate
///   outside the slow-down band, proportional inside, at least min_rate), zero once within
///   stop_fraction x tolerance, idle after settle_s within the tolerance. Faults, each with zero
///   velocity sent to both axes and the state fault: move or home timeout (timeout); an
///   odometry error during a move (its timeout for a stale wheel, io_error; anything else,
///   e.g. not_ready, as fault); a bus that is off (fault) or closed (closed); a failed send
///   (io_error). When idle, service() refreshes position_deg and ignores odometry errors.
/// Heartbeat watch: while homing or moving (settling included), after the odometry read, each
///   service() checks both wheels' newest heartbeats and faults at once (zero velocity, state
///   fault) when one reports a non-zero axis_error (fault), an axis_state other than closed-loop
///   control once closed_loop_grace_s has passed since the first service() after home() (fault;
///   only heartbeats received after that point count), or when a wheel has had no heartbeat for
///   longer than heartbeat_timeout_s, counted from the later of its newest heartbeat and the
///   start of the operation (timeout). fault_detail() names the wheel (left/right, node id) and
///   the axis_error in hex, the axis_state, or the silence in ms. Checked before the odometry's
///   result, so an axis that trips is reported as such rather than as a stale wheel later.
///   home() does not clear an ODrive's errors (Clear_Errors): an axis still in error faults the
///   homing at its first service().
/// stop(): zero velocity to both axes at once (E-stop as the other turntables: the axes stay
///   in closed loop, holding). Leaves idle when homed (the heading stays known), unhomed when
///   homing was interrupted or never done, fault stays fault; a failed send leaves fault.
///
/// Sharing the odometry (the rule): this driver calls odometry.read() at every service() and
/// never reset(). The pose and timestamp a read() returns do not depend on who else reads, so
/// the mission's per-view reads (acquisition.cpp: pose x, y, theta and timestamp) are
/// undisturbed; OdometrySample::increment is relative to the previous read() by anyone, so
/// code sharing the odometry with this turntable must take differences of poses, not
/// increments. The odometry must outlive this object (the destructor does not touch it).
class OdriveSpinTurntable final : public hal::Turntable, private CanFrameSink {
 public:
  /// Validates the config and attaches the heartbeat routes. Sends nothing until home().
  /// Errors: invalid_argument, the router's attach errors (no_space, the bus's filter errors).
  static hal::Result<std::unique_ptr<OdriveSpinTurntable>> open(
      CanRouter& router, hal::Odometry& odometry, const OdriveSpinTurntableConfig& config);
  /// Sends zero velocity to both axes when it last commanded a non-zero one (best effort).
  ~OdriveSpinTurntable() override;
  OdriveSpinTurntable(const OdriveSpinTurntable&) = delete;
  OdriveSpinTurntable& operator=(const OdriveSpinTurntable&) = delete;

  hal::Result<void> home() override;
  hal::Result<void> move_to(double angle_deg) override;
  hal::Result<void> stop() override;
  hal::Result<void> service(std::uint64_t now_ns) override;
  [[nodiscard]] hal::TurntableStatus status() const noexcept override;

  [[nodiscard]] const OdriveSpinTurntableCounters& counters() const noexcept { return counters_; }
  /// The spin rate last commanded, deg/s, CCW positive (0 when stopped).
  [[nodiscard]] double commanded_rate_deg_per_s() const noexcept { return sent_rate_deg_; }
  [[nodiscard]] const OdriveSpinTurntableConfig& config() const noexcept { return config_; }
  /// Why the last fault (status().last_fault) happened, in words for an error line or a test,
  /// e.g. "left wheel (node 3): axis_error 0x00000040" or "right wheel (node 4): no
  /// heartbeat for 501 ms (heartbeat_timeout_s 500 ms)"; empty before any fault. Kept, like
  /// last_fault, until the next fault. Valid until the next call of a non-const member.
  [[nodiscard]] std::string_view fault_detail() const noexcept override {
    return {fault_detail_, fault_detail_size_};
  }

 private:
  OdriveSpinTurntable(CanRouter& router, hal::Odometry& odometry,
                      const OdriveSpinTurntableConfig& config) noexcept;
  hal::Result<void> send(const CanFrame& frame);
  /// Set_Input_Vel for `rate_deg` (CCW positive) to both axes: when the command period has
  /// passed, when stopping from a non-zero rate, or `at_once`.
  hal::Result<void> command_rate(double rate_deg, std::uint64_t now_ns, bool at_once = false);
  /// Zero velocity (best effort), then the fault state; `format` (printf) is the fault_detail.
  void fail(hal::Error error, const char* format, ...) noexcept
      __attribute__((format(printf, 3, 4)));
  void on_frame(const CanFrame& frame, std::uint64_t now_ns) noexcept override;
  /// The heartbeat watch of service() (see the class comment). Errors: fault, timeout (after
  /// fail()).
  hal::Result<void> check_heartbeats(std::uint64_t now_ns) noexcept;
  /// Reads the odometry and updates the unwrapped heading. Errors: the odometry's.
  hal::Result<void> read_heading();
  [[nodiscard]] double travelled_deg() const noexcept;
  hal::Result<void> service_move(std::uint64_t now_ns);

  enum class Phase : std::uint8_t { none, turning, settling };

  /// One wheel's newest heartbeat, as routed to on_frame().
  struct HeartbeatWatch {
    odrive::Heartbeat heartbeat{};
    std::uint64_t last_ns = 0;  ///< Router time of the newest heartbeat.
    bool seen = false;
  };
  static constexpr std::size_t kFaultDetailCapacity = 128;

  CanRouter& router_;
  hal::Odometry& odometry_;
  OdriveSpinTurntableConfig config_;
  hal::TurntableState state_ = hal::TurntableState::unhomed;
  Phase phase_ = Phase::none;
  bool homed_ = false;
  hal::Error fault_ = hal::Error::fault;
  bool have_heading_ = false;
  double last_theta_rad_ = 0.0;  ///< The odometry's newest heading, (-pi, pi].
  double heading_deg_ = 0.0;     ///< Unwrapped heading, deg CCW (continuous over turns).
  double home_heading_deg_ = 0.0;
  double position_deg_ = 0.0;
  double target_deg_ = 0.0;
  double start_heading_deg_ = 0.0;  ///< Unwrapped heading where the move started.
  double goal_deg_ = 0.0;           ///< Signed travel of the move along `direction`.
  bool overshot_ = false;           ///< This move passed the target by > tolerance.
  bool deadline_armed_ = false;
  std::uint64_t deadline_ns_ = 0;
  std::uint64_t watch_since_ns_ = 0;        ///< First service() of the running operation.
  std::uint64_t closed_loop_since_ns_ = 0;  ///< First service() after home().
  HeartbeatWatch wheels_[2]{};              ///< Left, right.
  char fault_detail_[kFaultDetailCapacity]{};
  std::size_t fault_detail_size_ = 0;
  std::uint64_t settle_end_ns_ = 0;
  std::uint64_t next_command_ns_ = 0;
  double sent_rate_deg_ = 0.0;
  bool sent_any_ = false;
  OdriveSpinTurntableCounters counters_{};
};

}  // namespace marvel::drivers::can
