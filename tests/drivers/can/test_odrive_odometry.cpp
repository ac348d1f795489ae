// ODrive CAN Simple odometry against two simulated axes on the loopback bus: HAL conformance,
// the differential-drive geometry and signs, stale and missing data, requests, no allocation,
// and one bus shared with the turntable drive.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <numbers>

#include "alloc_guard_catch.hpp"
#include "conformance/odometry_conformance.hpp"
#include "marvel/drivers/can/loopback_bus.hpp"
#include "marvel/drivers/can/mks_turntable.hpp"
#include "marvel/drivers/can/odrive_odometry.hpp"
#include "marvel/hal/turntable_wait.hpp"
#include "marvel/sim/devices/sim_device_clock.hpp"
#include "marvel/sim/devices/sim_mks_drive.hpp"
#include "marvel/sim/devices/sim_odrive_node.hpp"

using namespace marvel;
using namespace marvel::drivers;

namespace {

constexpr double kPi = std::numbers::pi;

can::OdriveOdometryConfig base_config() {
  can::OdriveOdometryConfig config;
  config.left_node = 3;
  config.right_node = 4;
  config.wheel_radius_m = 0.1;
  config.wheel_base_m = 0.5;
  config.stale_timeout_s = 0.1;
  return config;
}

sim::devices::SimOdriveNodeConfig node(std::uint8_t id, std::uint64_t encoder_period_ns) {
  sim::devices::SimOdriveNodeConfig config;
  config.node_id = id;
  config.encoder_period_ns = encoder_period_ns;
  config.start_pos_turns = 2.5 * id;  // arbitrary encoder origins
  return config;
}

struct OdoWorld {
  explicit OdoWorld(std::uint64_t encoder_period_ns = 10'000'000)
      : host(*medium.endpoint()),
        left_bus(*medium.endpoint()),
        right_bus(*medium.endpoint()),
        observer(*medium.endpoint()),
        router(host),
        left(left_bus, node(3, encoder_period_ns)),
        right(right_bus, node(4, encoder_period_ns)) {
    clock.add(left);
    clock.add(right);
  }
  can::LoopbackBus medium;
  can::LoopbackEndpoint& host;
  can::LoopbackEndpoint& left_bus;
  can::LoopbackEndpoint& right_bus;
  can::LoopbackEndpoint& observer;
  can::CanRouter router;
  sim::devices::SimOdriveNode left;
  sim::devices::SimOdriveNode right;
  sim::devices::SimDeviceClock clock{1'000'000};
};

struct OdometryRig {
  std::unique_ptr<OdoWorld> world;
  std::unique_ptr<hal::Odometry> odometry;
  void step() { world->clock.advance_ns(10'000'000); }
};

}  // namespace

TEST_CASE("OdriveOdometry on two simulated axes conforms to hal::Odometry") {
  conformance::odometry_suite([] {
    OdometryRig rig;
    rig.world = std::make_unique<OdoWorld>();
    rig.world->left.set_velocity(1.0);
    rig.world->right.set_velocity(1.3);
    rig.odometry =
        can::OdriveOdometry::open(rig.world->router, rig.world->clock, base_config()).value();
    return rig;
  });
}

TEST_CASE("Differential drive: straight, turning in place, and mirrored motors") {
  SECTION("straight: both wheels 1 turn/s for 1 s -> 2 pi r forward") {
    OdoWorld world;
    auto odo = can::OdriveOdometry::open(world.router, world.clock, base_config()).value();
    world.left.set_velocity(1.0);
    world.right.set_velocity(1.0);
    world.clock.advance_ns(20'000'000);
    const auto start = odo->read().value();
    world.clock.advance_ns(1'000'000'000);
    const auto end = odo->read().value();
    REQUIRE(end.pose.x_m - start.pose.x_m == Approx(2 * kPi * 0.1).epsilon(1e-3));
    REQUIRE(end.pose.y_m == Approx(0.0).margin(1e-9));
    REQUIRE(end.pose.theta_rad == Approx(0.0).margin(1e-9));
    REQUIRE(end.timestamp_ns > start.timestamp_ns);
  }
  SECTION("in place: left back, right forward -> theta = 2 * 2 pi r / base per turn") {
    OdoWorld world;
    auto odo = can::OdriveOdometry::open(world.router, world.clock, base_config()).value();
    world.left.set_velocity(-0.1);
    world.right.set_velocity(0.1);
    world.clock.advance_ns(20'000'000);
    const auto start = odo->read().value();
    world.clock.advance_ns(1'000'000'000);
    const auto end = odo->read().value();
    const double expected = 2.0 * (0.1 * 2 * kPi * 0.1) / 0.5;
    REQUIRE(std::remainder(end.pose.theta_rad - start.pose.theta_rad, 2 * kPi) ==
            Approx(expected).epsilon(1e-3));
    // float32 positions (CAN Simple) leave sub-micrometre residues.
    REQUIRE(std::hypot(end.pose.x_m - start.pose.x_m, end.pose.y_m - start.pose.y_m) < 1e-6);
  }
  SECTION("mirrored right motor: right_sign -1 with the right axis turning backwards") {
    OdoWorld world;
    auto config = base_config();
    config.right_sign = -1;
    auto odo = can::OdriveOdometry::open(world.router, world.clock, config).value();
    world.left.set_velocity(0.5);
    world.right.set_velocity(-0.5);
    world.clock.advance_ns(20'000'000);
    const auto start = odo->read().value();
    world.clock.advance_ns(500'000'000);
    const auto end = odo->read().value();
    REQUIRE(end.pose.x_m - start.pose.x_m == Approx(0.25 * 2 * kPi * 0.1).epsilon(1e-3));
    REQUIRE(end.pose.theta_rad == Approx(0.0).margin(1e-9));
  }
}

TEST_CASE("DiffDriveIntegrator follows a constant-curvature arc exactly") {
  // Right wheel 2 turns, left 1 turn over many small updates: an arc of radius
  // R = base/2 * (dr + dl) / (dr - dl); compare with the closed form.
  can::DiffDriveIntegrator integrator(0.1, 0.5, 1, 1);
  integrator.update(0.0, 0.0);
  const int n = 7;
  for (int i = 1; i <= n; ++i) integrator.update(1.0 * i / n, 2.0 * i / n);
  const double dl = 2 * kPi * 0.1, dr = 2 * dl;
  const double theta = (dr - dl) / 0.5;
  const double radius = 0.5 * 0.5 * (dr + dl) / (dr - dl);
  REQUIRE(integrator.pose().theta_rad == Approx(std::remainder(theta, 2 * kPi)));
  REQUIRE(integrator.pose().x_m == Approx(radius * std::sin(theta)).margin(1e-12));
  REQUIRE(integrator.pose().y_m == Approx(radius * (1 - std::cos(theta))).margin(1e-12));
  const hal::Pose2 a{1.0, 2.0, 0.5}, b{1.5, 2.5, 1.0};
  const hal::Pose2 r = can::relative_pose(a, b);
  REQUIRE(a.x_m + std::cos(a.theta_rad) * r.x_m - std::sin(a.theta_rad) * r.y_m == Approx(b.x_m));
  REQUIRE(r.theta_rad == Approx(0.5));
}

TEST_CASE("Odometry: missing data is not_ready, silent axes are stale, recovery resumes") {
  OdoWorld world;
  auto odo = can::OdriveOdometry::open(world.router, world.clock, base_config()).value();
  REQUIRE(odo->read().error() == hal::Error::not_ready);
  world.right.set_silent(true);
  world.clock.advance_ns(50'000'000);
  REQUIRE(odo->read().error() == hal::Error::not_ready);  // the right wheel never reported
  REQUIRE(odo->left().seen);
  REQUIRE_FALSE(odo->right().seen);
  world.right.set_silent(false);
  world.clock.advance_ns(20'000'000);
  REQUIRE(odo->read().has_value());
  world.left.set_silent(true);
  world.clock.advance_ns(200'000'000);
  REQUIRE(odo->read().error() == hal::Error::timeout);
  REQUIRE(odo->left().stale);
  REQUIRE_FALSE(odo->right().stale);
  REQUIRE(odo->counters().stale_reads == 1);
  REQUIRE(odo->counters().not_ready_reads == 2);
  world.left.set_silent(false);
  world.clock.advance_ns(20'000'000);
  REQUIRE(odo->read().has_value());
}

TEST_CASE("Odometry: RTR requests for axes without cyclic messages, heartbeat errors counted") {
  OdoWorld world(0);  // no cyclic encoder messages
  auto config = base_config();
  config.request_period_s = 0.01;
  auto odo = can::OdriveOdometry::open(world.router, world.clock, config).value();
  world.left.set_velocity(1.0);
  world.right.set_velocity(1.0);
  world.left.set_axis_error(0x40);
  REQUIRE(odo->read().error() == hal::Error::not_ready);  // requests go out now
  for (int i = 0; i < 20; ++i) {
    world.clock.advance_ns(10'000'000);
    [[maybe_unused]] auto sample = odo->read();
  }
  const auto sample = odo->read();
  REQUIRE(sample.has_value());
  REQUIRE(odo->counters().requests_sent >= 40);
  REQUIRE(odo->left().heartbeat.axis_error == 0x40);
  REQUIRE(odo->counters().axis_errors >= 1);
  REQUIRE(odo->right().heartbeat.axis_state == odrive::kAxisStateClosedLoop);
  // A malformed estimate of the right node is counted and ignored.
  REQUIRE(
      world.observer
          .send(can::make_frame(odrive::arbitration_id(4, 9), std::vector<std::uint8_t>{1, 2, 3}))
          .has_value());
  REQUIRE(odo->read().has_value());
  REQUIRE(odo->right().malformed == 1);
}

TEST_CASE("Odometry config errors name the key") {
  auto config = base_config();
  config.right_node = config.left_node;
  REQUIRE(config.invalid_field() == "right_node");
  config = base_config();
  config.wheel_radius_m = -1;
  REQUIRE(config.invalid_field() == "wheel_radius_m");
  config = base_config();
  config.left_sign = 2;
  REQUIRE(config.invalid_field() == "left_sign");
  OdoWorld world;
  REQUIRE(can::OdriveOdometry::open(world.router, world.clock, config).error() ==
          hal::Error::invalid_argument);
}

TEST_CASE("Odometry: reading allocates nothing") {
  OdoWorld world;
  auto odo = can::OdriveOdometry::open(world.router, world.clock, base_config()).value();
  world.left.set_velocity(0.7);
  world.right.set_velocity(0.9);
  world.clock.advance_ns(20'000'000);
  int good = 0;
  MARVEL_REQUIRE_NO_ALLOCATIONS({
    for (int i = 0; i < 200; ++i) {
      world.clock.advance_ns(5'000'000);
      if (odo->read()) ++good;
    }
  });
  REQUIRE(good == 200);
}

TEST_CASE("Turntable drive and odometry axes share one bus through one router") {
  can::LoopbackBus medium;
  can::LoopbackEndpoint& host = *medium.endpoint();
  can::CanRouter router(host);
  sim::devices::SimMksDrive drive(*medium.endpoint(), {});
  sim::devices::SimOdriveNode left(*medium.endpoint(), node(3, 10'000'000));
  sim::devices::SimOdriveNode right(*medium.endpoint(), node(4, 10'000'000));
  left.set_velocity(0.5);
  right.set_velocity(0.5);
  sim::devices::SimDeviceClock clock(1'000'000);
  clock.add(drive);
  clock.add(left);
  clock.add(right);
  can::MksTurntableConfig table_config;
  auto table = can::MksTurntable::open(router, table_config).value();
  auto odo = can::OdriveOdometry::open(router, clock, base_config()).value();
  // Only the turntable is serviced while it homes and turns; the odometry frames it pumps
  // reach the odometry, which is then up to date without reading in between.
  REQUIRE(table->home().has_value());
  REQUIRE(hal::wait_until_idle(*table, clock, 10'000'000'000).has_value());
  REQUIRE(table->move_to(90.0).has_value());
  REQUIRE(hal::wait_until_idle(*table, clock, 10'000'000'000).has_value());
  REQUIRE(table->status().position_deg == Approx(90.0).margin(0.05));
  REQUIRE(odo->left().estimates > 10);
  const std::uint64_t elapsed_ns = clock.now_ns();
  const auto sample = odo->read();
  REQUIRE(sample.has_value());
  REQUIRE(sample->pose.x_m ==
          Approx(0.5 * 2 * kPi * 0.1 * static_cast<double>(elapsed_ns) * 1e-9).margin(0.01));
  REQUIRE(table->counters().unexpected_reply == 0);
  REQUIRE(router.unrouted() == 0);
}
