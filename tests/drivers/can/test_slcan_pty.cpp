// The slcan bus's tty layer over a pseudo-terminal: set-up commands, frames both ways, BEL,
// garbage and a vanished adapter.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <string>

#include "alloc_guard_catch.hpp"
#include "marvel/drivers/can/slcan_bus.hpp"

using namespace marvel;
using namespace marvel::drivers;

namespace {

/// A pty pair: the test plays the adapter on `master`; the bus gets `slave`.
struct Pty {
  int master = -1;
  int slave = -1;
  Pty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return;
    slave = ::open(::ptsname(master), O_RDWR | O_NOCTTY);
    termios tio{};
    ::tcgetattr(master, &tio);
    ::cfmakeraw(&tio);
    ::tcsetattr(master, TCSANOW, &tio);
  }
  ~Pty() {
    if (master >= 0) ::close(master);
  }
  void write(const std::string& text) const {
    REQUIRE(::write(master, text.data(), text.size()) == static_cast<ssize_t>(text.size()));
  }
  std::string read_available() const {
    std::string out;
    char buf[256];
    for (;;) {
      pollfd pfd{master, POLLIN, 0};
      if (::poll(&pfd, 1, 50) <= 0) break;
      const ssize_t n = ::read(master, buf, sizeof buf);
      if (n <= 0) break;
      out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
  }
};

/// Receives with a short wait (the pty delivers asynchronously).
hal::Result<bool> receive_within(can::CanBus& bus, can::CanFrame& out) {
  for (int i = 0; i < 100; ++i) {
    auto got = bus.receive(out);
    if (!got || *got) return got;
    pollfd pfd{bus.poll_fd(), POLLIN, 0};
    ::poll(&pfd, 1, 10);
  }
  return false;
}

}  // namespace

TEST_CASE("slcan over a pty: set-up, frames both ways, errors counted") {
  Pty pty;
  REQUIRE(pty.slave >= 0);
  pty.write("\a\r\r");  // the adapter refuses 'C' (it was closed), accepts 'S6' and 'O'
  can::SlcanConfig config;
  auto opened = can::SlcanBus::adopt(pty.slave, config);
  REQUIRE(opened.has_value());
  can::SlcanBus& bus = **opened;
  REQUIRE(pty.read_available() == "C\rS6\rO\r");
  REQUIRE(bus.poll_fd() == pty.slave);

  REQUIRE(bus.send(can::make_frame(0x123, std::vector<std::uint8_t>{0xDE, 0xAD})).has_value());
  REQUIRE(pty.read_available() == "t1232DEAD\r");
  REQUIRE(bus.counters().tx_frames == 1);

  pty.write("z\rnoise!\rt0012CAFE\r\a" + std::string(80, '7') + "\rT1ABCDEF00\rF08\r");
  can::CanFrame got;
  REQUIRE(receive_within(bus, got).value());
  REQUIRE(got == can::make_frame(0x001, std::vector<std::uint8_t>{0xCA, 0xFE}));
  REQUIRE(receive_within(bus, got).value());
  REQUIRE(got.extended);
  REQUIRE(got.id == 0x1ABCDEF0);
  REQUIRE(got.dlc == 0);
  REQUIRE_FALSE(bus.receive(got).value());
  const auto counters = bus.counters();
  REQUIRE(counters.rx_frames == 2);
  REQUIRE(counters.garbage == 2);    // "noise!" and the overlong line
  REQUIRE(counters.tx_errors == 1);  // BEL
  REQUIRE(counters.overruns == 1);   // F08: data overrun
  REQUIRE(bus.state() == can::CanBusState::error_active);

  REQUIRE(bus.add_filter({0x200, 0x7FF, false}).has_value());
  pty.write("t1000\rt2000\r");
  REQUIRE(receive_within(bus, got).value());
  REQUIRE(got.id == 0x200);
  REQUIRE(bus.counters().filtered == 1);

  // Sending and receiving allocate nothing.
  pty.write("t2002ABCD\rt3000\r");
  bool received = false;
  MARVEL_REQUIRE_NO_ALLOCATIONS({
    for (int i = 0; i < 100 && !received; ++i) {
      received = bus.receive(got).value_or(false);
      if (!received) ::usleep(2000);
    }
    for (int i = 0; i < 10; ++i) {
      [[maybe_unused]] auto sent =
          bus.send(can::make_frame(0x10, std::array<std::uint8_t, 2>{1, 2}));
    }
  });
  REQUIRE(received);
  REQUIRE(got.data[0] == 0xAB);
  REQUIRE(pty.read_available().size() == 10 * 10);  // "t0102" + "0102" + CR

  pty.write("F20\r");  // error passive
  REQUIRE_FALSE(receive_within(bus, got).value());
  REQUIRE(bus.state() == can::CanBusState::error_passive);
}

TEST_CASE("slcan set-up refused by the adapter is a protocol error, a closed adapter is closed") {
  {
    Pty pty;
    REQUIRE(pty.slave >= 0);
    pty.write("\r\r\a");  // 'O' refused
    REQUIRE(can::SlcanBus::adopt(pty.slave, {}).error() == hal::Error::protocol_error);
  }
  {
    Pty pty;
    REQUIRE(pty.slave >= 0);
    // Nothing answers: the set-up gives up within its bound.
    REQUIRE(can::SlcanBus::adopt(pty.slave, {}).error() == hal::Error::protocol_error);
  }
  {
    Pty pty;
    REQUIRE(pty.slave >= 0);
    ::close(pty.master);  // hung up before the set-up: closed, and no endless loop
    pty.master = -1;
    REQUIRE(can::SlcanBus::adopt(pty.slave, {}).error() == hal::Error::closed);
  }
  Pty pty;
  REQUIRE(pty.slave >= 0);
  pty.write("\r\r\r");
  auto bus = can::SlcanBus::adopt(pty.slave, {});
  REQUIRE(bus.has_value());
  ::close(pty.master);
  pty.master = -1;
  can::CanFrame got;
  const auto result = (*bus)->receive(got);
  REQUIRE_FALSE(result.has_value());
  REQUIRE(result.error() == hal::Error::closed);
  REQUIRE((*bus)->state() == can::CanBusState::closed);
  REQUIRE((*bus)->send(can::make_frame(1, std::vector<std::uint8_t>{})).error() ==
          hal::Error::closed);
}
