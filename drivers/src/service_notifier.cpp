// The service manager's notifications (see service_notifier.hpp).
#include "marvel/drivers/service_notifier.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <utility>

namespace marvel::drivers {

namespace {

std::optional<std::string> variable(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr) return std::nullopt;
  return std::string(value);
}

std::optional<std::uint64_t> whole_number(std::string_view text) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc{} || end != text.data() + text.size()) return std::nullopt;
  return v;
}

}  // namespace

ServiceEnvironment ServiceEnvironment::current() {
  ServiceEnvironment env;
  env.notify_socket = variable("NOTIFY_SOCKET").value_or("");
  env.watchdog_usec = variable("WATCHDOG_USEC");
  env.watchdog_pid = variable("WATCHDOG_PID");
  env.pid = static_cast<long>(::getpid());
  return env;
}

std::expected<ServiceNotifier, std::string> ServiceNotifier::open(const ServiceEnvironment& env) {
  ServiceNotifier n;
  if (env.watchdog_usec) {
    const auto usec = whole_number(*env.watchdog_usec);
    if (!usec || *usec == 0 || *usec > 3'600'000'000ULL) {
      return std::unexpected("WATCHDOG_USEC: \"" + *env.watchdog_usec +
                             "\" is not a watchdog period in microseconds (1..3600000000)");
    }
    bool ours = true;
    if (env.watchdog_pid) {
      const auto pid = whole_number(*env.watchdog_pid);
      if (!pid) {
        return std::unexpected("WATCHDOG_PID: \"" + *env.watchdog_pid + "\" is not a process id");
      }
      ours = static_cast<long>(*pid) == env.pid;
    }
    if (ours) n.watchdog_ns_ = *usec * 1000;
  }
  if (env.notify_socket.empty()) {
    n.watchdog_ns_ = 0;  // nobody to tell
    return n;
  }
  const std::string& path = env.notify_socket;
  if (path.front() != '/' && path.front() != '@') {
    return std::unexpected("NOTIFY_SOCKET: \"" + path +
                           "\" is neither an absolute path nor an @abstract name");
  }
  if (path.size() >= sizeof(n.address_.sun_path)) {
    return std::unexpected("NOTIFY_SOCKET: \"" + path + "\" is longer than " +
                           std::to_string(sizeof(n.address_.sun_path) - 1) + " bytes");
  }
  n.address_.sun_family = AF_UNIX;
  std::memcpy(n.address_.sun_path, path.data(), path.size());
  if (path.front() == '@') n.address_.sun_path[0] = '\0';  // abstract: no terminating NUL
  n.address_size_ = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path.size() +
                                           (path.front() == '@' ? 0 : 1));
  n.fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (n.fd_ < 0) {
    return std::unexpected("NOTIFY_SOCKET: cannot make a socket: " +
                           std::string(std::strerror(errno)));
  }
  return n;
}

ServiceNotifier::ServiceNotifier(ServiceNotifier&& other) noexcept { *this = std::move(other); }

ServiceNotifier& ServiceNotifier::operator=(ServiceNotifier&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    address_ = other.address_;
    address_size_ = other.address_size_;
    watchdog_ns_ = other.watchdog_ns_;
    last_keep_alive_ns_ = other.last_keep_alive_ns_;
    kept_alive_ = other.kept_alive_;
    counters_ = other.counters_;
  }
  return *this;
}

ServiceNotifier::~ServiceNotifier() {
  if (fd_ >= 0) ::close(fd_);
}

hal::Result<void> ServiceNotifier::send(std::string_view first, std::string_view status) {
  if (fd_ < 0) return {};
  std::size_t n = std::min(first.size(), message_.size());
  std::copy_n(first.data(), n, message_.data());
  if (!status.empty()) {
    const std::string_view prefix = first.empty() ? "STATUS=" : "\nSTATUS=";
    const std::size_t text_at = std::min(n + prefix.size(), message_.size());
    for (const std::string_view part : {prefix, status}) {
      const std::size_t take = std::min(part.size(), message_.size() - n);
      std::copy_n(part.data(), take, message_.data() + n);
      n += take;
    }
    // A status is one line: a newline in it would start another assignment.
    std::replace(message_.data() + text_at, message_.data() + n, '\n', ' ');
  }
  const ssize_t sent = ::sendto(fd_, message_.data(), n, MSG_DONTWAIT | MSG_NOSIGNAL,
                                reinterpret_cast<const sockaddr*>(&address_), address_size_);
  if (sent < 0) {
    ++counters_.failed;
    return std::unexpected(errno == EAGAIN || errno == EWOULDBLOCK ? hal::Error::busy
                                                                   : hal::Error::io_error);
  }
  ++counters_.sent;
  return {};
}

hal::Result<void> ServiceNotifier::ready(std::string_view status_text) {
  return send("READY=1", status_text);
}

hal::Result<void> ServiceNotifier::status(std::string_view text) { return send({}, text); }

hal::Result<void> ServiceNotifier::stopping() { return send("STOPPING=1", {}); }

hal::Result<void> ServiceNotifier::keep_alive(std::uint64_t now_ns) {
  if (fd_ < 0 || watchdog_ns_ == 0) return {};
  if (kept_alive_ && now_ns - last_keep_alive_ns_ < watchdog_ns_ / 2) return {};
  kept_alive_ = true;
  last_keep_alive_ns_ = now_ns;
  auto sent = send("WATCHDOG=1", {});
  if (sent) ++counters_.keepalives;
  return sent;
}

}  // namespace marvel::drivers
