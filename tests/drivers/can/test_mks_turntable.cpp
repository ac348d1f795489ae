// The MKS SERVO42D/57D turntable driver against the simulated drive on the loopback bus: HAL
// conformance, byte-exact commands, timeouts, faults, malformed replies, no allocation.
#include <catch2/catch.hpp>

#include <memory>
#include <vector>

#include "alloc_guard_catch.hpp"
#include "conformance/turntable_conformance.hpp"
#include "marvel/drivers/can/loopback_bus.hpp"
#include "marvel/drivers/can/mks_turntable.hpp"
#include "marvel/hal/turntable_wait.hpp"
#include "marvel/sim/devices/sim_device_clock.hpp"
#include "marvel/sim/devices/sim_mks_drive.hpp"

using namespace marvel;
using namespace marvel::drivers;
using can::CanFrame;

namespace {

constexpr std::uint64_t kSecond = 1'000'000'000;

can::MksTurntableConfig table_config(can::MksPositionMode mode = can::MksPositionMode::pulses) {
  can::MksTurntableConfig config;
  config.node_id = 1;
  config.pulses_per_rev = 3200;
  config.gear_ratio = 3.0;
  config.speed_rpm = 300;
  config.home_timeout_s = 5.0;
  config.move_timeout_s = 5.0;
  config.position_mode = mode;
  return config;
}

/// The bus, the simulated drive, an observer node and the clock that services the drive.
struct MksWorld {
  explicit MksWorld(const sim::devices::SimMksDriveConfig& drive_config = {})
      : host(*medium.endpoint()),
        drive_bus(*medium.endpoint()),
        observer(*medium.endpoint()),
        router(host),
        drive(drive_bus, drive_config) {
    clock.add(drive);
  }
  can::LoopbackBus medium;
  can::LoopbackEndpoint& host;
  can::LoopbackEndpoint& drive_bus;
  can::LoopbackEndpoint& observer;
  can::CanRouter router;
  sim::devices::SimMksDrive drive;
  sim::devices::SimDeviceClock clock{1'000'000};
};

struct TurntableRig {
  std::unique_ptr<MksWorld> world;
  std::unique_ptr<hal::Turntable> turntable;
  hal::Clock* clock = nullptr;
};

TurntableRig make_rig(can::MksPositionMode mode) {
  TurntableRig rig;
  rig.world = std::make_unique<MksWorld>();
  auto opened = can::MksTurntable::open(rig.world->router, table_config(mode));
  REQUIRE(opened.has_value());
  rig.turntable = std::move(*opened);
  rig.clock = &rig.world->clock;
  return rig;
}

CanFrame reply_frame(std::vector<std::uint8_t> body, bool good_crc = true) {
  body.push_back(static_cast<std::uint8_t>(drivers::mks::checksum(1, body) + (good_crc ? 0 : 1)));
  return can::make_frame(1, body);
}

}  // namespace

TEST_CASE("MksTurntable (0xFE pulses) on the simulated drive conforms to hal::Turntable") {
  conformance::turntable_suite([] { return make_rig(can::MksPositionMode::pulses); }, 0.05,
                               10 * kSecond);
}

TEST_CASE("MksTurntable (0xF5 axis) on the simulated drive conforms to hal::Turntable") {
  conformance::turntable_suite([] { return make_rig(can::MksPositionMode::axis); }, 0.05,
                               10 * kSecond);
}

TEST_CASE("MKS config: angle <-> pulses and axis from pulses per revolution and gear ratio") {
  MksWorld world;
  auto table = can::MksTurntable::open(world.router, table_config()).value();
  REQUIRE(table->pulses_for(45.0) == 1200);  // 45/360 * 3 * 3200
  REQUIRE(table->axis_for(45.0) == 6144);    // 45/360 * 3 * 0x4000
  REQUIRE(table->degrees_for_axis(6144) == Approx(45.0));
  can::MksTurntableConfig bad = table_config();
  bad.node_id = 0;
  REQUIRE(bad.invalid_field() == "node_id");
  bad = table_config();
  bad.speed_rpm = 4000;
  REQUIRE(bad.invalid_field() == "speed");
  bad = table_config();
  bad.gear_ratio = 600.0;  // 600 * 0x4000 > 24-bit target
  bad.position_mode = can::MksPositionMode::axis;
  REQUIRE(bad.invalid_field() == "gear_ratio");
  REQUIRE(can::MksTurntable::open(world.router, bad).error() == hal::Error::invalid_argument);
}

TEST_CASE("MKS commands on the wire are the manual's bytes") {
  MksWorld world;
  auto table = can::MksTurntable::open(world.router, table_config()).value();
  REQUIRE(table->home().has_value());
  CanFrame f;
  REQUIRE(world.observer.receive(f).value());
  REQUIRE(f.id == 1);
  REQUIRE(std::vector<std::uint8_t>(f.payload().begin(), f.payload().end()) ==
          std::vector<std::uint8_t>{0x91, 0x92});
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
  while (world.observer.receive(f).value()) {
  }
  REQUIRE(table->move_to(90.0).has_value());
  REQUIRE(world.observer.receive(f).value());
  // 0xFE, speed 300 = 0x012C, acc 2, target 2400 = 0x000960, CRC.
  const std::vector<std::uint8_t> body{0xFE, 0x01, 0x2C, 0x02, 0x00, 0x09, 0x60};
  std::vector<std::uint8_t> expected = body;
  expected.push_back(drivers::mks::checksum(1, body));
  REQUIRE(std::vector<std::uint8_t>(f.payload().begin(), f.payload().end()) == expected);
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
  REQUIRE(world.drive.axis() == 2400 * 0x4000 / 3200);
}

TEST_CASE("MKS: a drive that never finds home times out, stops the drive, and reads fault") {
  MksWorld world;
  world.drive.set_never_homes(true);
  auto table = can::MksTurntable::open(world.router, table_config()).value();
  REQUIRE(table->home().has_value());
  const std::uint64_t start = world.clock.now_ns();
  const auto result = hal::wait_until_idle(*table, world.clock, 60 * kSecond);
  REQUIRE(result.error() == hal::Error::timeout);
  REQUIRE(table->status().state == hal::TurntableState::fault);
  REQUIRE(table->status().last_fault == hal::Error::timeout);
  REQUIRE(world.clock.now_ns() - start <= 5 * kSecond + 10'000'000);
  REQUIRE(table->counters().timeouts == 1);
  world.clock.advance_ns(10'000'000);
  REQUIRE_FALSE(world.drive.busy());  // the emergency stop reached the drive
  REQUIRE(table->move_to(10.0).error() == hal::Error::not_ready);
  world.drive.set_never_homes(false);  // home() clears the fault
  REQUIRE(table->home().has_value());
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
}

TEST_CASE("MKS: a silent drive or corrupt checksums time out on the acknowledgement") {
  for (const bool corrupt : {false, true}) {
    INFO((corrupt ? "corrupt checksum" : "silent"));
    MksWorld world;
    if (corrupt) {
      world.drive.set_corrupt_checksum(true);
    } else {
      world.drive.set_silent(true);
    }
    auto table = can::MksTurntable::open(world.router, table_config()).value();
    REQUIRE(table->home().has_value());
    const std::uint64_t start = world.clock.now_ns();
    REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).error() == hal::Error::timeout);
    REQUIRE(world.clock.now_ns() - start < kSecond);  // reply_timeout_s, not home_timeout_s
    if (corrupt) {
      REQUIRE(table->counters().bad_checksum >= 1);
    } else {
      REQUIRE(table->counters().replies == 0);
    }
  }
}

TEST_CASE("MKS: a move that never completes times out") {
  MksWorld world;
  auto table = can::MksTurntable::open(world.router, table_config()).value();
  REQUIRE(table->home().has_value());
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
  world.drive.set_never_completes(true);
  REQUIRE(table->move_to(180.0).has_value());
  REQUIRE(hal::wait_until_idle(*table, world.clock, 30 * kSecond).error() == hal::Error::timeout);
  REQUIRE(table->status().state == hal::TurntableState::fault);
}

TEST_CASE("MKS: on a bus that is off, commands fail with fault, the bus restart recovers") {
  MksWorld world;
  auto table = can::MksTurntable::open(world.router, table_config()).value();
  world.medium.set_bus_off(true);
  REQUIRE(table->home().error() == hal::Error::fault);
  REQUIRE(table->bus_state() == can::CanBusState::bus_off);
  REQUIRE(table->counters().bus_off == 1);
  REQUIRE(world.host.counters().bus_off == 1);
  world.medium.set_bus_off(false);
  REQUIRE(table->home().has_value());
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
  REQUIRE(table->counters().bus_off == 1);
}

TEST_CASE("MKS: bus-off during a move is the typed fault at the next service") {
  const bool during_homing = GENERATE(false, true);
  INFO((during_homing ? "homing" : "moving"));
  MksWorld world;
  auto table = can::MksTurntable::open(world.router, table_config()).value();
  if (!during_homing) {
    REQUIRE(table->home().has_value());
    REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
    REQUIRE(table->move_to(180.0).has_value());
  } else {
    REQUIRE(table->home().has_value());
  }
  for (int i = 0; i < 20; ++i) {  // under way, acknowledged
    world.clock.advance_ns(1'000'000);
    REQUIRE(table->service(world.clock.now_ns()).has_value());
  }
  REQUIRE(table->status().state ==
          (during_homing ? hal::TurntableState::homing : hal::TurntableState::moving));
  world.medium.set_bus_off(true);
  world.clock.advance_ns(1'000'000);
  // The first service after the bus went off reports it: no waiting for a timeout.
  REQUIRE(table->service(world.clock.now_ns()).error() == hal::Error::fault);
  REQUIRE(table->status().state == hal::TurntableState::fault);
  REQUIRE(table->status().last_fault == hal::Error::fault);
  REQUIRE(table->counters().bus_off == 1);
  REQUIRE(table->counters().timeouts == 0);
  REQUIRE(table->move_to(90.0).error() == hal::Error::not_ready);
  world.medium.set_bus_off(false);
  world.drive.service(world.clock.now_ns());
  REQUIRE(table->home().has_value());
  REQUIRE(hal::wait_until_idle(*table, world.clock, 20 * kSecond).has_value());
  REQUIRE(table->move_to(90.0).has_value());
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
  REQUIRE(table->status().position_deg == Approx(90.0).margin(0.05));
}

TEST_CASE("MKS: bus-off reported by another driver's pump of the shared router faults the move") {
  MksWorld world;
  auto table = can::MksTurntable::open(world.router, table_config()).value();
  REQUIRE(table->home().has_value());
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
  REQUIRE(table->move_to(270.0).has_value());
  REQUIRE(table->service(world.clock.now_ns()).has_value());
  world.medium.set_bus_off(true);
  REQUIRE(world.router.pump(world.clock.now_ns()).has_value());  // e.g. the odometry's read
  REQUIRE(table->service(world.clock.now_ns()).error() == hal::Error::fault);
}

TEST_CASE("MKS: error-passive is counted and the move goes on") {
  MksWorld world;
  auto table = can::MksTurntable::open(world.router, table_config()).value();
  REQUIRE(table->home().has_value());
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
  REQUIRE(table->move_to(120.0).has_value());
  REQUIRE(table->service(world.clock.now_ns()).has_value());
  world.medium.set_error_passive(true);
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
  REQUIRE(table->status().position_deg == Approx(120.0).margin(0.05));
  REQUIRE(table->bus_state() == can::CanBusState::error_passive);
  REQUIRE(table->counters().error_passive == 1);
  REQUIRE(table->counters().bus_off == 0);
  // Error-passive then bus-off: the fault.
  REQUIRE(table->move_to(200.0).has_value());
  REQUIRE(table->service(world.clock.now_ns()).has_value());
  world.medium.set_bus_off(true);
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).error() == hal::Error::fault);
  REQUIRE(table->counters().bus_off == 1);
}

TEST_CASE("MKS: malformed replies are counted and ignored, fail statuses fault the move") {
  MksWorld world;
  auto table = can::MksTurntable::open(world.router, table_config()).value();
  REQUIRE(table->home().has_value());
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
  REQUIRE(table->move_to(90.0).has_value());
  REQUIRE(world.observer.send(reply_frame({0xFE, 0x02, 0x00})).has_value());        // length 4
  REQUIRE(world.observer.send(reply_frame({0x55})).has_value());                    // unknown
  REQUIRE(world.observer.send(reply_frame({0xFE, 0x02}, false)).has_value());       // bad CRC
  REQUIRE(world.observer.send(reply_frame({0x30, 0, 0, 0, 0, 0, 0})).has_value());  // unasked
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
  REQUIRE(table->status().position_deg == Approx(90.0).margin(0.05));
  REQUIRE(table->counters().wrong_length == 1);
  REQUIRE(table->counters().unknown_command == 1);
  REQUIRE(table->counters().bad_checksum == 1);
  REQUIRE(table->counters().unexpected_reply >= 1);

  REQUIRE(table->move_to(200.0).has_value());
  REQUIRE(table->service(world.clock.now_ns()).has_value());
  REQUIRE(world.observer.send(reply_frame({0xFE, 0x03})).has_value());  // end-limit stopped
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).error() == hal::Error::fault);
  REQUIRE(table->counters().drive_faults == 1);
}

TEST_CASE("MKS: without completion replies, the polled status ends the move") {
  sim::devices::SimMksDriveConfig drive;
  drive.active_replies = false;
  MksWorld world(drive);
  auto table = can::MksTurntable::open(world.router, table_config()).value();
  REQUIRE(table->home().has_value());
  // Homing completion comes only from 0xF1 polling: stopped after start.
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
  REQUIRE(table->move_to(135.0).has_value());
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
  REQUIRE(table->status().position_deg == Approx(135.0).margin(0.05));
}

TEST_CASE("MKS: servicing a move allocates nothing") {
  MksWorld world;
  auto table = can::MksTurntable::open(world.router, table_config()).value();
  REQUIRE(table->home().has_value());
  REQUIRE(hal::wait_until_idle(*table, world.clock, 10 * kSecond).has_value());
  bool idle = false;
  MARVEL_REQUIRE_NO_ALLOCATIONS({
    if (table->move_to(270.0)) {
      for (int i = 0; i < 5000 && !idle; ++i) {
        world.clock.advance_ns(1'000'000);
        idle = table->service(world.clock.now_ns()).has_value() &&
               table->status().state == hal::TurntableState::idle;
      }
    }
  });
  REQUIRE(idle);
  REQUIRE(table->status().position_deg == Approx(270.0).margin(0.05));
}
