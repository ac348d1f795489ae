// HAL interface: the camera turntable (or a robot turning in place): home, move to angle, state.
#pragma once

#include <cmath>
#include <cstdint>
#include <string_view>

#include "marvel/hal/error.hpp"

namespace marvel::hal {

enum class TurntableState : std::uint8_t {
  unhomed,  ///< Position unknown: home() must run before move_to().
  homing,   ///< A home() command is in progress.
  idle,     ///< Homed and at rest at position_deg.
  moving,   ///< A move_to() command is in progress.
  fault,    ///< Stopped on a fault (missed home, drive error, timeout); home() clears it.
};

/// `angle_deg` taken modulo 360 into [0, 360), the range of TurntableStatus::position_deg.
[[nodiscard]] inline double wrap_degrees(double angle_deg) noexcept {
  double d = std::fmod(angle_deg, 360.0);
  if (d < 0.0) d += 360.0;
  return d >= 360.0 ? 0.0 : d;
}

struct TurntableStatus {
  TurntableState state = TurntableState::unhomed;
  double position_deg =
      0.0;  ///< Current angle, degrees, counter-clockwise seen from above, [0, 360).
  double target_deg = 0.0;          ///< Target of the running or last move.
  Error last_fault = Error::fault;  ///< Meaningful when state == fault.
};

/// A rotary stage about the vertical axis through the left camera's focal point (thesis 2.3.5).
///
/// Commands are non-blocking: home() and move_to() start an operation and return at once;
/// service() advances it and must be called from the main loop at least every poll period
/// (its duration is bounded). Completion is seen in status(). A blocking helper is
/// hal::wait_until_idle (turntable_wait.hpp). One thread uses a turntable.
class Turntable {
 public:
  virtual ~Turntable() = default;

  /// Starts homing. Errors: busy (a move is running), io_error.
  virtual Result<void> home() = 0;
  /// Starts an absolute move to `angle_deg` (any real value, taken modulo 360).
  /// Errors: not_ready (unhomed or fault), busy, invalid_argument (non-finite), io_error.
  virtual Result<void> move_to(double angle_deg) = 0;
  /// Stops at once (emergency stop); the position stays known if the device keeps it.
  virtual Result<void> stop() = 0;
  /// Advances the running operation using the time `now_ns` of the monotonic clock.
  /// Errors: the fault that stopped the operation (timeout, fault, protocol_error, io_error);
  /// the state then reads fault.
  virtual Result<void> service(std::uint64_t now_ns) = 0;

  [[nodiscard]] virtual TurntableStatus status() const noexcept = 0;
  /// What the last fault was, in the driver's words ("right wheel (node 4): axis_error
  /// 0x00000040"), when it knows more than status().last_fault says; empty otherwise. Valid
  /// until the next call on the turntable. Allocates nothing.
  [[nodiscard]] virtual std::string_view fault_detail() const noexcept { return {}; }
};

}  // namespace marvel::hal
