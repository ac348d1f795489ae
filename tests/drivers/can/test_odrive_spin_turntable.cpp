// The drive base as a turntable (OdriveSpinTurntable) against two simulated ODrive axes and the
// real OdriveOdometry on the loopback bus: HAL conformance, 18 views at 20 deg, kinematics and
// signs, faults (silent wheel, timeouts), the heartbeat watch (axis error, closed loop lost or
// never reached, silent heartbeats), stop, argument errors, codecs, no allocation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "alloc_guard_catch.hpp"
#include "conformance/turntable_conformance.hpp"
#include "marvel/drivers/can/loopback_bus.hpp"
#include "marvel/drivers/can/odrive_odometry.hpp"
#include "marvel/drivers/can/odrive_protocol.hpp"
#include "marvel/drivers/can/odrive_spin_turntable.hpp"
#include "marvel/hal/turntable_wait.hpp"
#include "marvel/sim/devices/sim_device_clock.hpp"
#include "marvel/sim/devices/sim_odrive_node.hpp"

using namespace marvel;
using namespace marvel::drivers;
using can::CanFrame;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::uint64_t kSecond = 1'000'000'000;
constexpr std::uint8_t kLeft = 3;
constexpr std::uint8_t kRight = 4;

can::OdriveOdometryConfig base_config(int left_sign = 1, int right_sign = 1) {
  can::OdriveOdometryConfig config;
  config.left_node = kLeft;
  config.right_node = kRight;
  config.wheel_radius_m = 0.1;
  config.wheel_base_m = 0.5;
  config.left_sign = left_sign;
  config.right_sign = right_sign;
  config.stale_timeout_s = 0.1;
  return config;
}

can::OdriveSpinTurntableConfig spin_config(int left_sign = 1, int right_sign = 1) {
  can::OdriveSpinTurntableConfig config;  // the documented defaults
  config.base = base_config(left_sign, right_sign);
  return config;
}

sim::devices::SimOdriveNodeConfig node(std::uint8_t id) {
  sim::devices::SimOdriveNodeConfig config;
  config.node_id = id;
  config.start_pos_turns = 1.75 * id;  // arbitrary encoder origins
  return config;
}

/// A commanded setpoint seen on the wire.
struct VelCommand {
  std::uint8_t node = 0;
  float vel = 0.0F;
};

/// The bus, two simulated wheel axes, an observer of the commands, and the clock.
struct SpinWorld {
  SpinWorld()
      : host(*medium.endpoint()),
        left_bus(*medium.endpoint()),
        right_bus(*medium.endpoint()),
        observer(*medium.endpoint()),
        router(host),
        left(left_bus, node(kLeft)),
        right(right_bus, node(kRight)) {
    clock.add(left);
    clock.add(right);
    for (const std::uint8_t n : {kLeft, kRight}) {
      for (const std::uint32_t command : {odrive::kSetInputVel, odrive::kSetAxisState}) {
        (void)observer.add_filter({odrive::arbitration_id(n, command), 0x7FF, false});
      }
    }
  }
  /// The robot's true heading since the start, deg CCW, from the simulated wheel positions.
  [[nodiscard]] double true_heading_deg(int left_sign, int right_sign) const {
    const double circumference = 2 * kPi * 0.1;
    const double dl = left_sign * (left.position_turns() - 1.75 * kLeft) * circumference;
    const double dr = right_sign * (right.position_turns() - 1.75 * kRight) * circumference;
    return (dr - dl) / 0.5 * 180.0 / kPi;
  }
  /// Drains the observer: the Set_Input_Vel commands since the last call (axis-state frames
  /// counted in axis_states).
  std::vector<VelCommand> commands() {
    std::vector<VelCommand> out;
    CanFrame f;
    while (observer.receive(f).value()) {
      if (odrive::command_of(f.id) == odrive::kSetAxisState) {
        ++axis_states;
        continue;
      }
      const auto v = odrive::decode_set_input_vel(f);
      REQUIRE(v.has_value());
      out.push_back({odrive::node_of(f.id), v->vel_turns_per_s});
    }
    return out;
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
  int axis_states = 0;
};

/// Declared in destruction order: the turntable goes first, then the odometry, then the world.
struct SpinRig {
  std::unique_ptr<SpinWorld> world;
  std::unique_ptr<can::OdriveOdometry> odometry;
  std::unique_ptr<hal::Turntable> turntable;
  hal::Clock* clock = nullptr;
  [[nodiscard]] can::OdriveSpinTurntable& spin() const {
    return static_cast<can::OdriveSpinTurntable&>(*turntable);
  }
};

SpinRig make_rig(const can::OdriveSpinTurntableConfig& config = spin_config()) {
  SpinRig rig;
  rig.world = std::make_unique<SpinWorld>();
  rig.odometry =
      can::OdriveOdometry::open(rig.world->router, rig.world->clock, config.base).value();
  auto opened = can::OdriveSpinTurntable::open(rig.world->router, *rig.odometry, config);
  REQUIRE(opened.has_value());
  rig.turntable = std::move(*opened);
  rig.clock = &rig.world->clock;
  return rig;
}

double angle_error(double a, double b) { return std::fabs(std::remainder(a - b, 360.0)); }

void home(SpinRig& rig) {
  REQUIRE(rig.turntable->home().has_value());
  REQUIRE(hal::wait_until_idle(*rig.turntable, *rig.clock, 5 * kSecond).has_value());
  REQUIRE(rig.turntable->status().state == hal::TurntableState::idle);
}

/// Services the turntable every 1 ms of simulated time for at most `limit_ms` ms, until a
/// service() fails; returns the last result.
hal::Result<void> service_for(SpinRig& rig, int limit_ms) {
  for (int i = 0; i < limit_ms; ++i) {
    rig.world->clock.advance_ns(1'000'000);
    if (auto result = rig.turntable->service(rig.world->clock.now_ns()); !result) return result;
  }
  return {};
}

/// The newest Set_Input_Vel of each axis in `sent` (NaN when the axis got none).
std::pair<float, float> last_velocities(const std::vector<VelCommand>& sent) {
  float left = std::numeric_limits<float>::quiet_NaN();
  float right = left;
  for (const VelCommand& c : sent) (c.node == kLeft ? left : right) = c.vel;
  return {left, right};
}

/// After a fault: both axes were last told zero velocity and the robot stands still.
void check_stopped(SpinWorld& w) {
  const auto [left, right] = last_velocities(w.commands());
  CHECK(left == 0.0F);
  CHECK(right == 0.0F);
  w.clock.advance_ns(1'000'000);  // the axes obey from their next tick
  const double l = w.left.position_turns(), r = w.right.position_turns();
  w.clock.advance_ns(100'000'000);
  CHECK(w.left.position_turns() == l);
  CHECK(w.right.position_turns() == r);
}

}  // namespace

TEST_CASE("ODrive CAN Simple: Set_Axis_State and Set_Input_Vel on the wire") {
  const CanFrame state = odrive::encode_set_axis_state(5, odrive::kAxisStateClosedLoop);
  CHECK(state.id == (5u << 5 | 0x007));
  CHECK(std::vector<std::uint8_t>(state.payload().begin(), state.payload().end()) ==
        std::vector<std::uint8_t>{8, 0, 0, 0});
  const CanFrame vel = odrive::encode_set_input_vel(5, {1.0F, -2.0F});
  CHECK(vel.id == (5u << 5 | 0x00D));
  CHECK_FALSE(vel.remote);
  // 1.0f = 0x3F800000, -2.0f = 0xC0000000, little-endian.
  CHECK(std::vector<std::uint8_t>(vel.payload().begin(), vel.payload().end()) ==
        std::vector<std::uint8_t>{0, 0, 0x80, 0x3F, 0, 0, 0, 0xC0});
  const auto decoded = odrive::decode_set_input_vel(vel);
  REQUIRE(decoded.has_value());
  CHECK(decoded->vel_turns_per_s == 1.0F);
  CHECK(decoded->torque_ff_nm == -2.0F);
  CanFrame short_frame = vel;
  short_frame.dlc = 3;
  CHECK(odrive::decode_set_input_vel(short_frame).error() == odrive::DecodeError::wrong_length);
  CHECK(odrive::decode_set_input_vel(state).error() == odrive::DecodeError::wrong_command);
  const CanFrame nan =
      odrive::encode_set_input_vel(5, {std::numeric_limits<float>::quiet_NaN(), 0.0F});
  CHECK(odrive::decode_set_input_vel(nan).error() == odrive::DecodeError::not_finite);
}

TEST_CASE("Spin kinematics: wheel turns/s = rate x track / 2 / (2 pi r), opposite, signed") {
  const auto v = can::spin_wheel_velocities(base_config(), 1.0);  // 1 rad/s CCW
  const double expected = 1.0 * 0.5 / 2.0 / (2 * kPi * 0.1);
  CHECK(v.right_turns_per_s == Approx(expected));
  CHECK(v.left_turns_per_s == Approx(-expected));
  const auto mirrored = can::spin_wheel_velocities(base_config(1, -1), 1.0);
  CHECK(mirrored.right_turns_per_s == Approx(-expected));
  CHECK(mirrored.left_turns_per_s == Approx(-expected));
  const auto cw = can::spin_wheel_velocities(base_config(), -1.0);
  CHECK(cw.right_turns_per_s == Approx(-expected));
}

TEST_CASE("OdriveSpinTurntable on two simulated axes conforms to hal::Turntable") {
  conformance::turntable_suite([] { return make_rig(); }, spin_config().tolerance_deg,
                               30 * kSecond);
}

TEST_CASE("Spin turntable: home, then 18 moves of 20 deg, turning CCW, within the tolerance") {
  SpinRig rig = make_rig();
  SpinWorld& w = *rig.world;
  home(rig);
  CHECK(w.axis_states == 0);  // not read yet: commands() drains
  (void)w.commands();
  CHECK(w.axis_states == 2);  // closed loop requested on both axes
  const double true_home = w.true_heading_deg(1, 1);
  const auto config = spin_config();
  const double full_rate_turns =
      config.spin_rate_deg_per_s * kPi / 180.0 * 0.5 / 2.0 / (2 * kPi * 0.1);
  double max_reported_error = 0.0, max_true_error = 0.0, sum_true_error = 0.0;
  double min_s = 1e9, max_s = 0.0, sum_s = 0.0;
  bool all_ccw = true;
  for (int view = 1; view <= 18; ++view) {  // the 18th back to 0 = 360
    const double target = 20.0 * view;
    REQUIRE(rig.turntable->move_to(target).has_value());
    REQUIRE(rig.turntable->service(w.clock.now_ns()).has_value());
    // The first command of a 20 deg step (outside the 10 deg band) is the full spin rate.
    const auto first = w.commands();
    REQUIRE(first.size() == 2);
    CHECK(first[0].node == kLeft);
    CHECK(first[0].vel == Approx(-full_rate_turns).epsilon(1e-6));
    CHECK(first[1].node == kRight);
    CHECK(first[1].vel == Approx(full_rate_turns).epsilon(1e-6));
    const std::uint64_t start = w.clock.now_ns();
    REQUIRE(hal::wait_until_idle(*rig.turntable, w.clock, 30 * kSecond).has_value());
    const double seconds = static_cast<double>(w.clock.now_ns() - start) * 1e-9;
    for (const VelCommand& c : w.commands()) {
      // CCW: the left wheel never forwards, the right never backwards.
      if (c.node == kLeft ? c.vel > 0.0F : c.vel < 0.0F) all_ccw = false;
    }
    const double reported = rig.turntable->status().position_deg;
    const double truth = w.true_heading_deg(1, 1) - true_home;
    INFO("view " << view << " reported " << reported << " true " << truth);
    CHECK(angle_error(reported, target) <= config.tolerance_deg);
    CHECK(angle_error(truth, target) <= config.tolerance_deg);
    // What the mission reads at the view: the odometry pose, undisturbed by the turntable's
    // reads (heading = home heading + position; the robot stays on the spot).
    const auto sample = rig.odometry->read();
    REQUIRE(sample.has_value());
    CHECK(angle_error(sample->pose.theta_rad * 180.0 / kPi, truth) < 0.01);
    CHECK(std::hypot(sample->pose.x_m, sample->pose.y_m) < 1e-4);
    max_reported_error = std::max(max_reported_error, angle_error(reported, target));
    max_true_error = std::max(max_true_error, angle_error(truth, target));
    sum_true_error += angle_error(truth, target);
    min_s = std::min(min_s, seconds);
    max_s = std::max(max_s, seconds);
    sum_s += seconds;
  }
  CHECK(all_ccw);
  const auto& counters = rig.spin().counters();
  CHECK(counters.overshoots == 0);
  CHECK(counters.moves == 18);
  CHECK(counters.send_failures == 0);
  CHECK(counters.timeouts == 0);
  // The heartbeat watch saw both axes' heartbeats (10 per simulated second each) throughout
  // and never faulted.
  CHECK(counters.heartbeats >= 2 * 18);
  CHECK(counters.malformed_heartbeats == 0);
  CHECK(counters.axis_faults == 0);
  CHECK(counters.heartbeat_timeouts == 0);
  CHECK(rig.spin().fault_detail().empty());
  CHECK(rig.spin().commanded_rate_deg_per_s() == 0.0);
  std::printf(
      "odrive-spin 18 moves of 20 deg: final error max %.4f deg reported, max %.4f / mean %.4f "
      "deg true; overshoots %llu; time per move %.3f-%.3f s (mean %.3f s); %llu commands\n",
      max_reported_error, max_true_error, sum_true_error / 18.0,
      static_cast<unsigned long long>(counters.overshoots), min_s, max_s, sum_s / 18.0,
      static_cast<unsigned long long>(counters.commands_sent));
}

TEST_CASE("Spin turntable: mirrored right motor turns the robot CCW with same-sign axes") {
  SpinRig rig = make_rig(spin_config(1, -1));
  SpinWorld& w = *rig.world;
  home(rig);
  (void)w.commands();
  const double true_home = w.true_heading_deg(1, -1);
  REQUIRE(rig.turntable->move_to(20.0).has_value());
  REQUIRE(rig.turntable->service(w.clock.now_ns()).has_value());
  const auto first = w.commands();
  REQUIRE(first.size() == 2);
  CHECK(first[0].vel < 0.0F);
  CHECK(first[1].vel < 0.0F);  // mirrored: backwards on the axis is forwards on the ground
  REQUIRE(hal::wait_until_idle(*rig.turntable, w.clock, 10 * kSecond).has_value());
  CHECK(angle_error(w.true_heading_deg(1, -1) - true_home, 20.0) <= 0.5);
}

TEST_CASE("Spin turntable: clockwise boards turn the other way, a target just behind is no turn") {
  SECTION("direction -1: 340 deg is 20 deg clockwise") {
    auto config = spin_config();
    config.direction = -1;
    SpinRig rig = make_rig(config);
    home(rig);
    const double true_home = rig.world->true_heading_deg(1, 1);
    const std::uint64_t start = rig.world->clock.now_ns();
    REQUIRE(rig.turntable->move_to(340.0).has_value());
    REQUIRE(hal::wait_until_idle(*rig.turntable, *rig.clock, 30 * kSecond).has_value());
    CHECK(rig.world->clock.now_ns() - start < 3 * kSecond);
    CHECK(rig.world->true_heading_deg(1, 1) - true_home == Approx(-20.0).margin(0.5));
    CHECK(angle_error(rig.turntable->status().position_deg, 340.0) <= 0.5);
  }
  SECTION("a target behind by less than the tolerance: corrected backwards, not a full turn") {
    SpinRig rig = make_rig();
    home(rig);
    REQUIRE(rig.turntable->move_to(20.0).has_value());
    REQUIRE(hal::wait_until_idle(*rig.turntable, *rig.clock, 30 * kSecond).has_value());
    const double at = rig.turntable->status().position_deg;
    const std::uint64_t start = rig.world->clock.now_ns();
    REQUIRE(rig.turntable->move_to(at - 0.4).has_value());
    REQUIRE(hal::wait_until_idle(*rig.turntable, *rig.clock, 30 * kSecond).has_value());
    CHECK(rig.world->clock.now_ns() - start < 1 * kSecond);
    CHECK(angle_error(rig.turntable->status().position_deg, at - 0.4) <= 0.5);
    // Behind by more than the tolerance: the board's direction, the long way round.
    REQUIRE(rig.turntable->move_to(rig.turntable->status().position_deg - 5.0).has_value());
    REQUIRE(rig.turntable->service(rig.clock->now_ns()).has_value());
    CHECK(rig.spin().commanded_rate_deg_per_s() == Approx(30.0));
  }
}

TEST_CASE("Spin turntable: a wheel that goes silent faults the move with zero velocity") {
  SpinRig rig = make_rig();
  SpinWorld& w = *rig.world;
  home(rig);
  REQUIRE(rig.turntable->move_to(90.0).has_value());
  REQUIRE(service_for(rig, 200).has_value());
  (void)w.commands();
  w.right.set_silent(true);
  const hal::Result<void> result = service_for(rig, 500);
  REQUIRE_FALSE(result.has_value());
  CHECK(result.error() == hal::Error::timeout);  // the odometry's stale wheel
  CHECK(rig.turntable->status().state == hal::TurntableState::fault);
  CHECK(rig.turntable->status().last_fault == hal::Error::timeout);
  CHECK(rig.spin().counters().odometry_faults == 1);
  const auto sent = w.commands();
  REQUIRE(sent.size() >= 2);
  CHECK(sent[sent.size() - 2].vel == 0.0F);
  CHECK(sent[sent.size() - 1].vel == 0.0F);
  // The axes obey (from their next tick): the robot stands still.
  w.clock.advance_ns(1'000'000);
  const double pos = w.left.position_turns();
  w.clock.advance_ns(100'000'000);
  CHECK(w.left.position_turns() == pos);
  // Faulted: no move until homed again; homing clears the fault once the wheel is back.
  CHECK(rig.turntable->move_to(10.0).error() == hal::Error::not_ready);
  w.right.set_silent(false);
  home(rig);
}

TEST_CASE("Spin turntable: timeouts fault with zero velocity") {
  SECTION("a move that cannot finish in move_timeout_s") {
    auto config = spin_config();
    config.move_timeout_s = 0.5;
    SpinRig rig = make_rig(config);
    home(rig);
    REQUIRE(rig.turntable->move_to(90.0).has_value());  // 3 s at 30 deg/s
    const std::uint64_t start = rig.clock->now_ns();
    const auto result = hal::wait_until_idle(*rig.turntable, *rig.clock, 10 * kSecond);
    REQUIRE_FALSE(result.has_value());
    CHECK(result.error() == hal::Error::timeout);
    CHECK(rig.clock->now_ns() - start <= kSecond / 2 + 2'000'000);
    CHECK(rig.turntable->status().state == hal::TurntableState::fault);
    CHECK(rig.spin().counters().timeouts == 1);
    CHECK(rig.spin().commanded_rate_deg_per_s() == 0.0);
    const auto sent = rig.world->commands();
    REQUIRE(sent.size() >= 2);
    CHECK(sent.back().vel == 0.0F);
  }
  SECTION("homing without odometry data") {
    SpinRig rig = make_rig();
    rig.world->left.set_silent(true);
    REQUIRE(rig.turntable->home().has_value());
    const std::uint64_t start = rig.clock->now_ns();
    const auto result = hal::wait_until_idle(*rig.turntable, *rig.clock, 10 * kSecond);
    REQUIRE_FALSE(result.has_value());
    CHECK(result.error() == hal::Error::timeout);
    CHECK(rig.turntable->status().state == hal::TurntableState::fault);
    // A wheel that says nothing has no heartbeat either: the heartbeat watch names it after
    // heartbeat_timeout_s, long before home_timeout_s.
    CHECK(rig.clock->now_ns() - start == 501'000'000);
    CHECK(rig.spin().fault_detail() ==
          "left wheel (node 3): no heartbeat for 501 ms (heartbeat_timeout_s 500 ms)");
    CHECK(rig.spin().counters().heartbeat_timeouts == 1);
    CHECK(rig.spin().counters().timeouts == 0);
  }
  SECTION("homing without odometry data, the heartbeat watch off: home_timeout_s") {
    auto config = spin_config();
    config.heartbeat_timeout_s = 0.0;
    SpinRig rig = make_rig(config);
    rig.world->left.set_silent(true);
    REQUIRE(rig.turntable->home().has_value());
    const std::uint64_t start = rig.clock->now_ns();
    const auto result = hal::wait_until_idle(*rig.turntable, *rig.clock, 10 * kSecond);
    REQUIRE_FALSE(result.has_value());
    CHECK(result.error() == hal::Error::timeout);
    CHECK(rig.clock->now_ns() - start == 5 * kSecond);
    CHECK(rig.spin().counters().timeouts == 1);
    CHECK(rig.spin().fault_detail() == "home: no odometry heading within home_timeout_s (5000 ms)");
  }
}

TEST_CASE("Spin turntable: stop() while moving sends zero velocity at once and stays homed") {
  SpinRig rig = make_rig();
  SpinWorld& w = *rig.world;
  home(rig);
  REQUIRE(rig.turntable->move_to(180.0).has_value());
  REQUIRE(service_for(rig, 300).has_value());
  (void)w.commands();
  REQUIRE(rig.turntable->stop().has_value());
  const auto sent = w.commands();
  REQUIRE(sent.size() == 2);
  CHECK(sent[0].vel == 0.0F);
  CHECK(sent[1].vel == 0.0F);
  CHECK(rig.turntable->status().state == hal::TurntableState::idle);
  w.clock.advance_ns(50'000'000);
  REQUIRE(rig.turntable->service(w.clock.now_ns()).has_value());
  const double stopped_at = rig.turntable->status().position_deg;
  CHECK(stopped_at > 5.0);
  CHECK(stopped_at < 15.0);
  w.clock.advance_ns(200'000'000);
  REQUIRE(rig.turntable->service(w.clock.now_ns()).has_value());
  CHECK(rig.turntable->status().position_deg == Approx(stopped_at).margin(1e-6));
  CHECK(w.commands().empty());  // idle: nothing is sent
}

TEST_CASE("Spin turntable: argument and state errors") {
  SpinRig rig = make_rig();
  CHECK(rig.turntable->move_to(20.0).error() == hal::Error::not_ready);
  home(rig);
  CHECK(rig.turntable->move_to(std::numeric_limits<double>::quiet_NaN()).error() ==
        hal::Error::invalid_argument);
  REQUIRE(rig.turntable->move_to(20.0).has_value());
  CHECK(rig.turntable->move_to(40.0).error() == hal::Error::busy);
  CHECK(rig.turntable->home().error() == hal::Error::busy);
  auto bad = spin_config();
  bad.min_rate_deg_per_s = 40.0;
  CHECK(bad.invalid_field() == "min_rate_deg_per_s");
  bad = spin_config();
  bad.slowdown_band_deg = 0.1;
  CHECK(bad.invalid_field() == "slowdown_band_deg");
  bad = spin_config();
  bad.direction = 0;
  CHECK(bad.invalid_field() == "direction");
  bad = spin_config();
  bad.heartbeat_timeout_s = -0.1;
  CHECK(bad.invalid_field() == "heartbeat_timeout_s");
  bad.heartbeat_timeout_s = 61.0;
  CHECK(bad.invalid_field() == "heartbeat_timeout_s");
  bad.heartbeat_timeout_s = 0.0;  // off
  CHECK(bad.invalid_field().empty());
  bad.closed_loop_grace_s = std::numeric_limits<double>::quiet_NaN();
  CHECK(bad.invalid_field() == "closed_loop_grace_s");
  bad.closed_loop_grace_s = 61.0;
  CHECK(bad.invalid_field() == "closed_loop_grace_s");
  bad = spin_config();
  bad.base.wheel_base_m = 0.0;
  CHECK(bad.invalid_field() == "wheel_base_m");
  CHECK(can::OdriveSpinTurntable::open(rig.world->router, *rig.odometry, bad).error() ==
        hal::Error::invalid_argument);
}

TEST_CASE("Spin turntable: homing and moving allocate nothing") {
  SpinRig rig = make_rig();
  SpinWorld& w = *rig.world;
  w.clock.advance_ns(20'000'000);
  int good = 0;
  MARVEL_REQUIRE_NO_ALLOCATIONS({
    if (rig.turntable->home() && hal::wait_until_idle(*rig.turntable, w.clock, 5 * kSecond)) {
      ++good;
    }
    for (int view = 1; view < 6; ++view) {
      if (rig.turntable->move_to(20.0 * view) &&
          hal::wait_until_idle(*rig.turntable, w.clock, 30 * kSecond)) {
        ++good;
      }
      CanFrame f;
      while (w.observer.receive(f).value()) {
      }
    }
    // The heartbeat watch's faults, with their details, allocate nothing either.
    if (rig.turntable->move_to(0.0) && rig.turntable->service(w.clock.now_ns())) {
      w.left.set_axis_error(0x800);
      if (!service_for(rig, 200)) ++good;
    }
    w.left.set_axis_error(0);
    w.clock.advance_ns(100'000'000);  // a heartbeat without the error
    if (rig.turntable->home() && hal::wait_until_idle(*rig.turntable, w.clock, 5 * kSecond)) {
      ++good;
    }
    w.right.set_heartbeat_silent(true);
    if (rig.turntable->move_to(90.0) && !service_for(rig, 2000)) ++good;
    CanFrame f;
    while (w.observer.receive(f).value()) {
    }
  });
  CHECK(good == 9);
  CHECK(rig.spin().counters().axis_faults == 1);
  CHECK(rig.spin().counters().heartbeat_timeouts == 1);
  CHECK(rig.spin().fault_detail().starts_with("right wheel (node 4): no heartbeat for "));
}

TEST_CASE("Spin turntable: an axis error mid-move faults within one heartbeat period") {
  SpinRig rig = make_rig();
  SpinWorld& w = *rig.world;
  home(rig);
  REQUIRE(rig.turntable->move_to(90.0).has_value());
  REQUIRE(service_for(rig, 200).has_value());
  (void)w.commands();
  // The axis reports the error and keeps driving (the simulated axis does not disarm), so only
  // the heartbeat can tell; without the watch the move would go on to 90 deg.
  w.left.set_axis_error(0x40);  // ODrive 0.5 AXIS_ERROR_MOTOR_FAILED
  const std::uint64_t injected = w.clock.now_ns();
  const auto result = service_for(rig, 2000);
  REQUIRE_FALSE(result.has_value());
  CHECK(result.error() == hal::Error::fault);
  CHECK(w.clock.now_ns() - injected <= 100'000'000 + 1'000'000);  // one heartbeat period
  CHECK(rig.turntable->status().state == hal::TurntableState::fault);
  CHECK(rig.turntable->status().last_fault == hal::Error::fault);
  CHECK(rig.turntable->status().position_deg < 30.0);
  CHECK(rig.spin().fault_detail() == "left wheel (node 3): axis_error 0x00000040");
  CHECK(rig.spin().counters().axis_faults == 1);
  CHECK(rig.spin().counters().odometry_faults == 0);
  CHECK(rig.spin().commanded_rate_deg_per_s() == 0.0);
  check_stopped(w);
  // Homing again while the axis is still in error faults at its first service, the same way.
  CHECK(rig.turntable->move_to(10.0).error() == hal::Error::not_ready);
  REQUIRE(rig.turntable->home().has_value());
  const auto again = hal::wait_until_idle(*rig.turntable, w.clock, 5 * kSecond);
  REQUIRE_FALSE(again.has_value());
  CHECK(again.error() == hal::Error::fault);
  CHECK(rig.spin().fault_detail() == "left wheel (node 3): axis_error 0x00000040");
  // Cleared on the axis: homes and moves again.
  w.left.set_axis_error(0);
  w.clock.advance_ns(100'000'000);  // its next heartbeat says so
  home(rig);
  REQUIRE(rig.turntable->move_to(20.0).has_value());
  REQUIRE(hal::wait_until_idle(*rig.turntable, w.clock, 10 * kSecond).has_value());
}

TEST_CASE("Spin turntable: the right axis error is named with its node, in hex") {
  SpinRig rig = make_rig();
  home(rig);
  REQUIRE(rig.turntable->move_to(90.0).has_value());
  REQUIRE(service_for(rig, 100).has_value());
  rig.world->right.set_axis_error(0x80000001U);
  REQUIRE_FALSE(service_for(rig, 2000).has_value());
  CHECK(rig.spin().fault_detail() == "right wheel (node 4): axis_error 0x80000001");
}

TEST_CASE("Spin turntable: an axis that leaves closed loop mid-move faults, the other stops") {
  SpinRig rig = make_rig();
  SpinWorld& w = *rig.world;
  home(rig);
  REQUIRE(rig.turntable->move_to(180.0).has_value());
  REQUIRE(service_for(rig, 800).has_value());  // past closed_loop_grace_s since home()
  (void)w.commands();
  // The right axis disarms (it stops; the left would go on turning the robot on its own).
  w.right.set_axis_state(odrive::kAxisStateIdle);
  const std::uint64_t dropped = w.clock.now_ns();
  const auto result = service_for(rig, 3000);
  REQUIRE_FALSE(result.has_value());
  CHECK(result.error() == hal::Error::fault);
  CHECK(w.clock.now_ns() - dropped <= 100'000'000 + 1'000'000);
  CHECK(rig.turntable->status().state == hal::TurntableState::fault);
  CHECK(rig.turntable->status().last_fault == hal::Error::fault);
  INFO(std::string(rig.spin().fault_detail()));
  CHECK(rig.spin().fault_detail().starts_with(
      "right wheel (node 4): axis_state 1 (idle), not closed_loop_control (8) "));
  CHECK(rig.spin().counters().axis_faults == 1);
  check_stopped(w);
}

TEST_CASE("Spin turntable: the closed-loop request has closed_loop_grace_s to take effect") {
  SECTION("an axis that arms within the grace: no fault") {
    SpinRig rig = make_rig();
    SpinWorld& w = *rig.world;
    w.left.set_axis_state(odrive::kAxisStateIdle);
    w.left.set_state_request_delay_ns(300'000'000);
    home(rig);
    REQUIRE(rig.turntable->move_to(40.0).has_value());
    REQUIRE(hal::wait_until_idle(*rig.turntable, w.clock, 10 * kSecond).has_value());
    CHECK(w.left.axis_state() == odrive::kAxisStateClosedLoop);
    CHECK(rig.spin().counters().axis_faults == 0);
    CHECK(angle_error(rig.turntable->status().position_deg, 40.0) <= 0.5);
  }
  SECTION("an axis that never arms: a fault once the grace has passed, not before") {
    SpinRig rig = make_rig();
    SpinWorld& w = *rig.world;
    w.left.set_axis_state(odrive::kAxisStateIdle);
    w.left.set_state_request_delay_ns(UINT64_MAX);     // ignores Set_Axis_State
    const std::uint64_t requested = w.clock.now_ns();  // home()'s first service is now
    home(rig);
    REQUIRE(rig.turntable->move_to(180.0).has_value());
    const auto result = service_for(rig, 3000);
    REQUIRE_FALSE(result.has_value());
    CHECK(result.error() == hal::Error::fault);
    const std::uint64_t after = w.clock.now_ns() - requested;
    CHECK(after > 500'000'000);
    CHECK(after <= 501'000'000);
    CHECK(rig.spin().fault_detail() ==
          "left wheel (node 3): axis_state 1 (idle), not closed_loop_control (8) 501 ms after "
          "the closed-loop request");
    check_stopped(w);
  }
  SECTION("a longer grace waits longer") {
    auto config = spin_config();
    config.closed_loop_grace_s = 1.5;
    SpinRig rig = make_rig(config);
    SpinWorld& w = *rig.world;
    w.left.set_axis_state(odrive::kAxisStateIdle);
    w.left.set_state_request_delay_ns(UINT64_MAX);
    const std::uint64_t requested = w.clock.now_ns();
    home(rig);
    REQUIRE(rig.turntable->move_to(180.0).has_value());
    REQUIRE_FALSE(service_for(rig, 3000).has_value());
    CHECK(w.clock.now_ns() - requested == 1'501'000'000);
  }
}

TEST_CASE("Spin turntable: heartbeats that stop fault after heartbeat_timeout_s, not before") {
  SECTION("the default 0.5 s") {
    SpinRig rig = make_rig();
    SpinWorld& w = *rig.world;
    home(rig);
    REQUIRE(rig.turntable->move_to(180.0).has_value());
    REQUIRE(service_for(rig, 250).has_value());
    (void)w.commands();
    // Only the heartbeats stop: the estimates go on, so the odometry is not stale.
    w.right.set_heartbeat_silent(true);
    const std::uint64_t last = rig.odometry->right().last_heartbeat_ns;
    REQUIRE(last > 0);
    const auto result = service_for(rig, 3000);
    REQUIRE_FALSE(result.has_value());
    CHECK(result.error() == hal::Error::timeout);
    const std::uint64_t silence = w.clock.now_ns() - last;
    CHECK(silence > 500'000'000);
    CHECK(silence <= 501'000'000);
    CHECK(rig.odometry->right().last_heartbeat_ns == last);
    CHECK(rig.turntable->status().state == hal::TurntableState::fault);
    CHECK(rig.turntable->status().last_fault == hal::Error::timeout);
    std::string expected = "right wheel (node 4): no heartbeat for ";
    expected += std::to_string(silence / 1'000'000);
    expected += " ms (heartbeat_timeout_s 500 ms)";
    CHECK(rig.spin().fault_detail() == expected);
    CHECK(rig.spin().counters().heartbeat_timeouts == 1);
    CHECK(rig.spin().counters().odometry_faults == 0);
    CHECK(rig.spin().counters().timeouts == 0);
    check_stopped(w);
  }
  SECTION("a longer timeout waits longer") {
    auto config = spin_config();
    config.heartbeat_timeout_s = 2.0;
    SpinRig rig = make_rig(config);
    home(rig);
    REQUIRE(rig.turntable->move_to(180.0).has_value());
    REQUIRE(service_for(rig, 250).has_value());
    rig.world->left.set_heartbeat_silent(true);
    const std::uint64_t last = rig.odometry->left().last_heartbeat_ns;
    REQUIRE_FALSE(service_for(rig, 5000).has_value());
    CHECK(rig.world->clock.now_ns() - last == 2'001'000'000);
    CHECK(rig.spin().fault_detail().starts_with("left wheel (node 3): no heartbeat for 2001 ms"));
  }
  SECTION("0 turns the silence check off: the move completes") {
    auto config = spin_config();
    config.heartbeat_timeout_s = 0.0;
    SpinRig rig = make_rig(config);
    home(rig);
    REQUIRE(rig.turntable->move_to(90.0).has_value());
    rig.world->right.set_heartbeat_silent(true);
    REQUIRE(hal::wait_until_idle(*rig.turntable, *rig.clock, 10 * kSecond).has_value());
    CHECK(rig.spin().counters().heartbeat_timeouts == 0);
  }
}
