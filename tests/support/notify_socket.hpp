// A service manager's notification socket for tests: an AF_UNIX datagram socket bound to a
// path (or an abstract name), whose messages the test reads, as systemd would.
#pragma once

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace marvel::test {

class NotifySocket {
 public:
  /// Binds a fresh socket named after `tag` and this process: a path in the temporary
  /// directory, or `@name` in the abstract namespace.
  explicit NotifySocket(const std::string& tag, bool abstract = false) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error("notify socket: socket() failed");
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    const std::string base = tag + "-" + std::to_string(::getpid());
    socklen_t size = 0;
    if (abstract) {
      name_ = "@" + base;
      std::memcpy(a.sun_path + 1, base.data(), base.size());
      size = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + base.size());
    } else {
      name_ = (std::filesystem::temp_directory_path() / (base + ".sock")).string();
      std::filesystem::remove(name_);
      std::memcpy(a.sun_path, name_.data(), name_.size());
      size = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name_.size() + 1);
    }
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), size) != 0) {
      ::close(fd_);
      throw std::runtime_error("notify socket: cannot bind " + name_);
    }
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
  ~NotifySocket() {
    stop_ = true;
    if (reader_.joinable()) reader_.join();
    ::close(fd_);
    if (!name_.starts_with('@')) std::filesystem::remove(name_);
  }

  /// Reads the messages as they arrive, on a thread of its own, as a service manager does (the
  /// kernel queues only a few datagrams: net.unix.max_dgram_qlen, often 10). Without it, a
  /// sender that does not wait has its messages dropped once the queue is full.
  void collect() {
    reader_ = std::thread([this] {
      while (!stop_) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 20) > 0) take();
      }
    });
  }

  /// What NOTIFY_SOCKET holds for it.
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

  /// The messages received so far (each datagram whole), in order, without waiting; each is
  /// returned once.
  [[nodiscard]] std::vector<std::string> received() {
    take();
    const std::lock_guard lock(mutex_);
    return std::exchange(messages_, {});
  }

 private:
  void take() {
    const std::lock_guard lock(mutex_);
    char buf[2048];
    for (;;) {
      const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
      if (n < 0) return;
      messages_.emplace_back(buf, static_cast<std::size_t>(n));
    }
  }

  int fd_ = -1;
  std::string name_;
  std::mutex mutex_;
  std::vector<std::string> messages_;
  std::atomic<bool> stop_{false};
  std::thread reader_;  // last: started by collect()
};

}  // namespace marvel::test
