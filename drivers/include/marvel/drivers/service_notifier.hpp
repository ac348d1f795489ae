// The service manager's notifications (systemd's sd_notify protocol, without libsystemd):
// readiness, status text, the watchdog's keep-alive and stopping, as datagrams to the socket
// the manager names in the environment.
#pragma once

#include <sys/socket.h>
#include <sys/un.h>

#include <array>
#include <cstdint>
#include <expected>
#include <optional>
#include <string>
#include <string_view>

#include "marvel/hal/error.hpp"

namespace marvel::drivers {

/// What the service manager put into the environment.
struct ServiceEnvironment {
  std::string notify_socket;  ///< NOTIFY_SOCKET: a path, or @name (abstract namespace).
  std::optional<std::string> watchdog_usec;  ///< WATCHDOG_USEC: the watchdog period.
  std::optional<std::string> watchdog_pid;   ///< WATCHDOG_PID: the process it is meant for.
  long pid = 0;                              ///< This process.

  /// From the process environment.
  [[nodiscard]] static ServiceEnvironment current();
};

/// What the notifier sent.
struct ServiceNotifierCounters {
  std::uint64_t sent = 0;
  std::uint64_t failed = 0;      ///< Datagrams the socket refused (full, gone): dropped.
  std::uint64_t keepalives = 0;  ///< WATCHDOG=1 among the sent.
};

/// Sends `KEY=value` lines to the manager's socket (AF_UNIX datagrams, never blocking: a full
/// socket drops the message and counts it). Without NOTIFY_SOCKET every call does nothing and
/// succeeds, so a process run by hand behaves the same. One thread; allocates nothing after
/// open().
class ServiceNotifier {
 public:
  static constexpr std::size_t kMaxMessage = 512;  ///< Longer status text is cut.

  /// Disabled: notifies nothing.
  ServiceNotifier() noexcept = default;
  /// Opens the socket `env` names. Errors name the variable and what is wrong with it
  /// ("WATCHDOG_USEC: \"abc\" is not a whole number of microseconds", "NOTIFY_SOCKET: ...").
  [[nodiscard]] static std::expected<ServiceNotifier, std::string> open(
      const ServiceEnvironment& env);

  ServiceNotifier(ServiceNotifier&& other) noexcept;
  ServiceNotifier& operator=(ServiceNotifier&& other) noexcept;
  ServiceNotifier(const ServiceNotifier&) = delete;
  ServiceNotifier& operator=(const ServiceNotifier&) = delete;
  ~ServiceNotifier();

  [[nodiscard]] bool enabled() const noexcept { return fd_ >= 0; }
  /// The watchdog period for this process, 0 when there is none.
  [[nodiscard]] std::uint64_t watchdog_period_ns() const noexcept { return watchdog_ns_; }

  /// READY=1 with a STATUS line.
  hal::Result<void> ready(std::string_view status);
  /// STATUS=<text> (what `systemctl status` shows).
  hal::Result<void> status(std::string_view text);
  /// STOPPING=1.
  hal::Result<void> stopping();
  /// WATCHDOG=1 when half the watchdog period has passed since the last one (`now_ns` on the
  /// monotonic clock; the first call sends). Does nothing without a watchdog.
  hal::Result<void> keep_alive(std::uint64_t now_ns);

  [[nodiscard]] const ServiceNotifierCounters& counters() const noexcept { return counters_; }

 private:
  hal::Result<void> send(std::string_view first, std::string_view status);

  int fd_ = -1;
  sockaddr_un address_{};
  socklen_t address_size_ = 0;
  std::uint64_t watchdog_ns_ = 0;
  std::uint64_t last_keep_alive_ns_ = 0;
  bool kept_alive_ = false;
  std::array<char, kMaxMessage> message_{};
  ServiceNotifierCounters counters_{};
};

}  // namespace marvel::drivers
