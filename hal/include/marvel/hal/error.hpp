// Error values of the hardware abstraction layer, shared by every device interface.
#pragma once

#include <cstdint>
#include <expected>
#include <string_view>

namespace marvel::hal {

/// What a HAL call can fail with. Drivers map their OS/protocol failures onto these; the
/// detail (errno, protocol code) goes to the driver's counters and log, not into the value.
enum class Error : std::uint8_t {
  not_supported,     ///< The device cannot do this at all (never a silent no-op).
  invalid_argument,  ///< A parameter is outside the documented range.
  not_ready,         ///< The device is not in a state that allows this (not started, not homed).
  busy,              ///< A previous command is still running.
  timeout,           ///< Nothing arrived / completed within the given time.
  device_not_found,  ///< The named device node, interface or line does not exist.
  io_error,          ///< The OS or the bus reported a failure.
  protocol_error,    ///< The device answered with something malformed or unexpected.
  corrupt_data,      ///< Stored or received data failed its integrity check.
  not_found,         ///< A named item (stored blob, recorded view) does not exist.
  no_space,          ///< The destination is too small or the medium is full.
  fault,             ///< The device reports a fault (drive error, missed home switch, bus-off).
  closed,            ///< The link or device has been closed or disconnected.
  cancelled,         ///< The caller stopped the operation (an operator's abort).
};

/// Stable name of an error, e.g. "timeout".
[[nodiscard]] std::string_view to_string(Error error) noexcept;

template <class T>
using Result = std::expected<T, Error>;

}  // namespace marvel::hal
