// SocketCAN raw-socket bus: the error-frame decoder (pure) and the thin socket layer.
#include "marvel/drivers/can/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace marvel::drivers::can {

std::string_view SocketCanConfig::invalid_field() const noexcept {
  if (interface.empty() || interface.size() >= IFNAMSIZ) return "interface";
  if (bitrate == 0 || bitrate > 1'000'000) return "bitrate";
  if (enobufs_wait_us > 100'000) return "enobufs_wait_us";
  return {};
}

// linux/can/error.h: the error class is in can_id (CAN_ERR_FLAG set), details in data[0..7]:
// data[1] controller status (CAN_ERR_CRTL_*), data[6]/data[7] the TX/RX error counters.
ErrorFrameInfo decode_error_frame(std::uint32_t error_class,
                                  const std::array<std::uint8_t, 8>& data) noexcept {
  ErrorFrameInfo info;
  info.bus_off = (error_class & CAN_ERR_BUSOFF) != 0;
  info.restarted = (error_class & CAN_ERR_RESTARTED) != 0;
  if ((error_class & CAN_ERR_CRTL) != 0) {
    const std::uint8_t crtl = data[1];
    info.error_passive = (crtl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
    info.error_warning = (crtl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0;
    info.overflow = (crtl & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0;
    info.back_to_active = (crtl & CAN_ERR_CRTL_ACTIVE) != 0;
  }
  info.protocol = (error_class & (CAN_ERR_PROT | CAN_ERR_BUSERROR | CAN_ERR_ACK | CAN_ERR_LOSTARB |
                                  CAN_ERR_TRX | CAN_ERR_TX_TIMEOUT)) != 0;
  if ((error_class & CAN_ERR_CNT) != 0) {
    info.tx_error_count = data[6];
    info.rx_error_count = data[7];
  }
  return info;
}

void apply_error_report(const ErrorFrameInfo& info, CanBusState& state,
                        CanBusCounters& counters) noexcept {
  ++counters.rx_errors;
  if (info.overflow) ++counters.overruns;
  if (info.restarted) {
    ++counters.restarts;
    state = CanBusState::error_active;
  }
  if (info.back_to_active && state != CanBusState::bus_off) state = CanBusState::error_active;
  if (info.error_warning && state == CanBusState::error_active) {
    ++counters.error_warning;
    state = CanBusState::error_warning;
  }
  if (info.error_passive && state != CanBusState::error_passive && state != CanBusState::bus_off) {
    ++counters.error_passive;
    state = CanBusState::error_passive;
  }
  if (info.bus_off && state != CanBusState::bus_off) {
    ++counters.bus_off;
    state = CanBusState::bus_off;
  }
}

namespace {

void sleep_us(std::uint32_t us) noexcept {
  timespec ts{static_cast<time_t>(us / 1'000'000), static_cast<long>(us % 1'000'000) * 1000L};
  while (::nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}

}  // namespace

SocketCanBus::SocketCanBus(int fd, const SocketCanConfig& config) noexcept
    : fd_(fd), enobufs_retries_(config.enobufs_retries), enobufs_wait_us_(config.enobufs_wait_us) {}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

hal::Result<std::unique_ptr<SocketCanBus>> SocketCanBus::open(const SocketCanConfig& config) {
  if (!config.invalid_field().empty()) return std::unexpected(hal::Error::invalid_argument);
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const bool missing = errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT || errno == EINVAL;
    return std::unexpected(missing ? hal::Error::not_supported : hal::Error::io_error);
  }
  const unsigned index = ::if_nametoindex(config.interface.c_str());
  if (index == 0) {
    ::close(fd);
    return std::unexpected(hal::Error::device_not_found);
  }
  const can_err_mask_t err_mask = config.error_frames ? CAN_ERR_MASK : 0;
  const int one = 1;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0 ||
      ::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) != 0) {
    ::close(fd);
    return std::unexpected(hal::Error::io_error);
  }
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return std::unexpected(errno == ENODEV ? hal::Error::device_not_found : hal::Error::io_error);
  }
  return std::unique_ptr<SocketCanBus>(new SocketCanBus(fd, config));
}

hal::Result<void> SocketCanBus::send(const CanFrame& frame) {
  if (!frame.valid()) {
    ++counters_.tx_errors;
    return std::unexpected(hal::Error::invalid_argument);
  }
  can_frame raw{};
  raw.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U) | (frame.remote ? CAN_RTR_FLAG : 0U);
  raw.len = frame.dlc;
  std::memcpy(raw.data, frame.data.data(), 8);
  for (std::uint32_t attempt = 0;; ++attempt) {
    const ssize_t n = ::write(fd_, &raw, sizeof raw);
    if (n == static_cast<ssize_t>(sizeof raw)) {
      ++counters_.tx_frames;
      return {};
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == ENOBUFS || errno == EAGAIN) && attempt < enobufs_retries_) {
      ++counters_.tx_retries;
      sleep_us(enobufs_wait_us_);
      continue;
    }
    ++counters_.tx_errors;
    if (n < 0 && (errno == ENOBUFS || errno == EAGAIN)) {
      return std::unexpected(hal::Error::busy);
    }
    if (state_ == CanBusState::bus_off) return std::unexpected(hal::Error::fault);
    if (n < 0 && errno == ENETDOWN) {
      state_ = CanBusState::closed;
      return std::unexpected(hal::Error::closed);
    }
    return std::unexpected(hal::Error::io_error);
  }
}

hal::Result<bool> SocketCanBus::receive(CanFrame& out) {
  // Error frames are consumed here; the loop is bounded so a flood cannot stall the caller.
  for (int i = 0; i < 64; ++i) {
    can_frame raw{};
    iovec iov{&raw, sizeof raw};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) return false;
      if (errno == ENETDOWN) {
        // A controller that went bus-off and was then taken down stays bus-off (the cause).
        if (state_ != CanBusState::bus_off) state_ = CanBusState::closed;
        return std::unexpected(hal::Error::closed);
      }
      return std::unexpected(hal::Error::io_error);
    }
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
        counters_.dropped += drops - last_drop_count_;  // the kernel's count is cumulative
        last_drop_count_ = drops;
      }
    }
    if (n != static_cast<ssize_t>(sizeof raw)) {
      ++counters_.garbage;
      continue;
    }
    if ((raw.can_id & CAN_ERR_FLAG) != 0) {
      std::array<std::uint8_t, 8> data{};
      std::memcpy(data.data(), raw.data, 8);
      apply_error_report(decode_error_frame(raw.can_id & CAN_ERR_MASK, data), state_, counters_);
      continue;
    }
    out = CanFrame{};
    out.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
    out.remote = (raw.can_id & CAN_RTR_FLAG) != 0;
    out.id = raw.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    out.dlc = raw.len <= 8 ? raw.len : std::uint8_t{8};
    std::memcpy(out.data.data(), raw.data, 8);
    ++counters_.rx_frames;
    return true;
  }
  return false;
}

hal::Result<void> SocketCanBus::add_filter(const CanFilter& filter) {
  if (auto added = filters_.add(filter); !added) return added;
  return apply_filters();
}

hal::Result<void> SocketCanBus::apply_filters() {
  can_filter raw[kMaxFilters]{};
  std::size_t n = 0;
  for (const CanFilter& f : filters_.filters()) {
    raw[n].can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0U);
    raw[n].can_mask = f.mask | CAN_EFF_FLAG;  // the frame kind must match too
    ++n;
  }
  const auto size = static_cast<socklen_t>(sizeof(can_filter) * n);
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, raw, size) != 0) {
    return std::unexpected(hal::Error::io_error);
  }
  return {};
}

}  // namespace marvel::drivers::can
