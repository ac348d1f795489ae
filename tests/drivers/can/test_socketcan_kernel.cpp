// SocketCAN on a real kernel interface (vcan0 in the bench VM): frames between two sockets,
// CAN_RAW_FILTER, error frames (bus-off, restart) decoded into the bus state, no allocation,
// the MKS turntable against the simulated drive and the ODrive odometry against two simulated
// axes, over the kernel bus.
// Exits 77 (skipped) when the kernel has no CAN sockets or no such interface. MARVEL_CAN_IF
// selects the interface (default vcan0).
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>
#include <array>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "alloc_guard.hpp"
#include "marvel/drivers/can/can_router.hpp"
#include "marvel/drivers/can/mks_turntable.hpp"
#include "marvel/drivers/can/odrive_odometry.hpp"
#include "marvel/drivers/can/socketcan_bus.hpp"
#include "marvel/drivers/monotonic_clock.hpp"
#include "marvel/hal/turntable_wait.hpp"
#include "marvel/sim/devices/sim_mks_drive.hpp"
#include "marvel/sim/devices/sim_odrive_node.hpp"

using namespace marvel;
using namespace marvel::drivers;

namespace {

int fail(const char* what) {
  std::printf("FAIL: %s\n", what);
  return 1;
}

/// A hal::Clock that services the simulated drive while the turntable waits on it.
class ServicingClock final : public hal::Clock {
 public:
  explicit ServicingClock(sim::devices::SimMksDrive& drive) : drive_(drive) {}
  [[nodiscard]] std::uint64_t now_ns() const noexcept override { return clock_.now_ns(); }
  void sleep_until_ns(std::uint64_t deadline_ns) noexcept override {
    drive_.service(clock_.now_ns());
    clock_.sleep_until_ns(deadline_ns);
  }

 private:
  sim::devices::SimMksDrive& drive_;
  MonotonicClock clock_;
};

/// Sends an error frame as a controller would report it (a virtual bus has no controller).
bool inject_error_frame(const std::string& interface, std::uint32_t error_class) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(::if_nametoindex(interface.c_str()));
  can_frame frame{};
  frame.can_id = CAN_ERR_FLAG | error_class;
  frame.len = CAN_ERR_DLC;
  const bool ok = ::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0 &&
                  ::write(fd, &frame, sizeof frame) == static_cast<ssize_t>(sizeof frame);
  ::close(fd);
  return ok;
}

bool receive_within(can::CanBus& bus, can::CanFrame& out, MonotonicClock& clock) {
  const std::uint64_t end = clock.now_ns() + 500'000'000;
  while (clock.now_ns() < end) {
    auto got = bus.receive(out);
    if (got && *got) return true;
    clock.sleep_until_ns(clock.now_ns() + 1'000'000);
  }
  return false;
}

}  // namespace

int main() {
  const char* env = std::getenv("MARVEL_CAN_IF");
  can::SocketCanConfig config;
  config.interface = env != nullptr && *env != '\0' ? env : "vcan0";
  auto a = can::SocketCanBus::open(config);
  if (!a && (a.error() == hal::Error::not_supported || a.error() == hal::Error::device_not_found)) {
    std::printf("no CAN sockets or no interface %s here (%s): skipped\n", config.interface.c_str(),
                std::string(hal::to_string(a.error())).c_str());
    return 77;
  }
  if (!a) return fail("open first socket");
  auto b = can::SocketCanBus::open(config);
  if (!b) return fail("open second socket");
  MonotonicClock clock;
  const auto frame = can::make_frame(0x123, std::vector<std::uint8_t>{1, 2, 3});
  if (!(*a)->send(frame)) return fail("send");
  can::CanFrame got;
  if (!receive_within(**b, got, clock) || !(got == frame)) return fail("frame did not arrive");
  if (!(*b)->add_filter({0x200, 0x7FF, false})) return fail("add_filter");
  if (!(*a)->send(can::make_frame(0x124, std::vector<std::uint8_t>{}))) return fail("send 0x124");
  if (!(*a)->send(can::make_frame(0x200, std::vector<std::uint8_t>{9}))) return fail("send 0x200");
  if (!receive_within(**b, got, clock) || got.id != 0x200) return fail("filter");
  // After open, send and receive allocate nothing.
  int received = 0;
  const auto report = test::measure_allocations([&] {
    for (int i = 0; i < 50; ++i) {
      if ((*a)->send(can::make_frame(0x200, std::array<std::uint8_t, 1>{7}))) {
        for (int tries = 0; tries < 100; ++tries) {
          auto r = (*b)->receive(got);
          if (r && *r) {
            ++received;
            break;
          }
        }
      }
    }
  });
  if (!report.clean()) return fail("send/receive allocated");
  if (received < 45) return fail("frames lost between two sockets");

  // Error frames: bus-off, then the controller's restart, reach the bus state and counters.
  if (!inject_error_frame(config.interface, CAN_ERR_BUSOFF)) return fail("inject bus-off");
  for (int i = 0; i < 100 && (*b)->state() != can::CanBusState::bus_off; ++i) {
    [[maybe_unused]] auto r = (*b)->receive(got);
    clock.sleep_until_ns(clock.now_ns() + 1'000'000);
  }
  if ((*b)->state() != can::CanBusState::bus_off || (*b)->counters().bus_off != 1) {
    return fail("bus-off error frame not decoded");
  }
  if (!inject_error_frame(config.interface, CAN_ERR_RESTARTED)) return fail("inject restart");
  for (int i = 0; i < 100 && (*b)->state() != can::CanBusState::error_active; ++i) {
    [[maybe_unused]] auto r = (*b)->receive(got);
    clock.sleep_until_ns(clock.now_ns() + 1'000'000);
  }
  if ((*b)->state() != can::CanBusState::error_active || (*b)->counters().restarts != 1) {
    return fail("restart error frame not decoded");
  }

  // The turntable over the kernel bus, against the simulated drive on its own socket.
  auto drive_bus = can::SocketCanBus::open(config);
  auto host_bus = can::SocketCanBus::open(config);
  if (!drive_bus || !host_bus) return fail("open drive/host sockets");
  sim::devices::SimMksDrive drive(**drive_bus, {});
  can::CanRouter router(**host_bus);
  can::MksTurntableConfig table_config;
  auto table = can::MksTurntable::open(router, table_config);
  if (!table) return fail("open turntable");
  ServicingClock servicing(drive);
  if (!(*table)->home() || !hal::wait_until_idle(**table, servicing, 20'000'000'000)) {
    return fail("home over vcan");
  }
  if (!(*table)->move_to(90.0) || !hal::wait_until_idle(**table, servicing, 20'000'000'000)) {
    return fail("move over vcan");
  }
  const double position = (*table)->status().position_deg;
  if (position < 89.9 || position > 90.1) return fail("position after the move");
  // The odometry over the kernel bus against two simulated axes, on their own sockets.
  auto left_bus = can::SocketCanBus::open(config);
  auto right_bus = can::SocketCanBus::open(config);
  if (!left_bus || !right_bus) return fail("open axis sockets");
  sim::devices::SimOdriveNode left(**left_bus, {0, 10'000'000, 100'000'000, 0.0});
  sim::devices::SimOdriveNode right(**right_bus, {1, 10'000'000, 100'000'000, 0.0});
  left.set_velocity(1.0);
  right.set_velocity(1.0);
  can::OdriveOdometryConfig odo_config;
  odo_config.stale_timeout_s = 0.5;  // the emulated machine is slow
  auto odometry = can::OdriveOdometry::open(router, clock, odo_config);
  if (!odometry) return fail("open odometry");
  const std::uint64_t odo_start = clock.now_ns();
  hal::Result<hal::OdometrySample> first = std::unexpected(hal::Error::not_ready);
  hal::Result<hal::OdometrySample> last = std::unexpected(hal::Error::not_ready);
  while (clock.now_ns() - odo_start < 1'000'000'000) {
    left.service(clock.now_ns());
    right.service(clock.now_ns());
    last = (*odometry)->read();
    if (!first && last) first = last;
    clock.sleep_until_ns(clock.now_ns() + 2'000'000);
  }
  if (!first || !last) return fail("odometry read");
  const double forward = last->pose.x_m - first->pose.x_m;
  std::printf("odometry: %.3f m forward in %.3f s (expected %.3f m/s), y %.4f m, theta %.4f rad\n",
              forward, static_cast<double>(last->timestamp_ns - first->timestamp_ns) * 1e-9,
              2 * 3.14159265 * odo_config.wheel_radius_m, last->pose.y_m, last->pose.theta_rad);
  // Both wheels turn forward at the same speed: a straight line. The two axes' estimates
  // arrive at slightly different times on the emulated machine (a few ms apart under load),
  // which turns the integrated pose by a few milliradians; a wrong wheel sign or radius would
  // spin it or stop it instead.
  const double seconds = static_cast<double>(last->timestamp_ns - first->timestamp_ns) * 1e-9;
  const double expected = 2 * 3.14159265 * odo_config.wheel_radius_m * seconds;
  if (!(forward > 0.5 * expected) || !(forward < 1.5 * expected) ||
      std::abs(last->pose.y_m) > 0.02 * forward || std::abs(last->pose.theta_rad) > 0.05) {
    return fail("odometry pose");
  }

  const auto counters = (*host_bus)->counters();
  std::printf("ok: rx %llu tx %llu errors %llu dropped %llu\n",
              static_cast<unsigned long long>(counters.rx_frames),
              static_cast<unsigned long long>(counters.tx_frames),
              static_cast<unsigned long long>(counters.rx_errors),
              static_cast<unsigned long long>(counters.dropped));
  return 0;
}
