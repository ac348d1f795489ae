// The GPIO step/dir turntable on scripted lines: HAL conformance, trapezoidal step timing with
// a bounded rate, direction set-up time, homing (also from on the switch), missed home,
// timeouts, line failures, no allocation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <memory>

#include "alloc_guard_catch.hpp"
#include "conformance/turntable_conformance.hpp"
#include "marvel/drivers/gpio/gpiod_lines.hpp"
#include "marvel/drivers/gpio/step_dir_turntable.hpp"
#include "marvel/hal/turntable_wait.hpp"
#include "marvel/sim/devices/scripted_gpio.hpp"
#include "marvel/sim/sim_clock.hpp"

using namespace marvel;
using namespace marvel::drivers;

namespace {

constexpr std::uint64_t kSecond = 1'000'000'000;

gpio::StepDirTurntableConfig table_config() {
  gpio::StepDirTurntableConfig config;
  config.step_line = "TT_STEP";
  config.dir_line = "TT_DIR";
  config.home_line = "TT_HOME";
  config.enable_line = "TT_EN";
  config.steps_per_rev = 400;
  config.gear_ratio = 4.0;  // 1600 steps per table revolution
  config.max_step_rate_hz = 4000.0;
  config.ramp_steps_per_s2 = 20000.0;
  config.start_step_rate_hz = 500.0;
  config.homing_step_rate_hz = 1000.0;
  config.home_angle_deg = 0.0;
  config.dir_setup_us = 20;
  config.home_timeout_s = 10.0;
  config.move_timeout_s = 10.0;
  return config;
}

sim::devices::ScriptedStepDirRigConfig rig_config(double start_deg = 123.0) {
  sim::devices::ScriptedStepDirRigConfig config;
  config.steps_per_table_rev = 1600;
  config.start_angle_deg = start_deg;
  config.home_angle_deg = 0.0;
  config.home_width_deg = 3.0;
  config.dir_setup_ns = 20'000;
  return config;
}

struct World {
  explicit World(double start_deg = 123.0,
                 const gpio::StepDirTurntableConfig& config = table_config())
      : rig(clock, rig_config(start_deg)),
        table(gpio::StepDirLines{rig.step(), rig.dir(), rig.home(), &rig.enable()}, clock, config) {
  }
  sim::SimClock clock;
  sim::devices::ScriptedStepDirRig rig;
  gpio::StepDirTurntable table;
};

struct TurntableRig {
  std::unique_ptr<World> world;
  hal::Turntable* turntable = nullptr;  // conformance uses ->
  hal::Clock* clock = nullptr;
};

}  // namespace

TEST_CASE("StepDirTurntable on scripted lines conforms to hal::Turntable") {
  conformance::turntable_suite(
      [] {
        TurntableRig rig;
        rig.world = std::make_unique<World>();
        rig.turntable = &rig.world->table;
        rig.clock = &rig.world->clock;
        return rig;
      },
      360.0 / 1600 + 1e-9, 10 * kSecond);
}

TEST_CASE("Step timing: trapezoid, bounded rate, direction set-up respected") {
  REQUIRE(gpio::step_interval_ns(0, 1000, 500, 4000, 20000) == 2'000'000);  // 1 / 500 Hz
  REQUIRE(gpio::step_interval_ns(500, 1000, 500, 4000, 20000) == 250'000);  // cruise
  REQUIRE(gpio::step_interval_ns(999, 1000, 500, 4000, 20000) == 2'000'000);
  REQUIRE(gpio::step_interval_ns(10, 1000, 500, 4000, 20000) ==
          gpio::step_interval_ns(989, 1000, 500, 4000, 20000));

  World world;
  REQUIRE(world.table.home().has_value());
  REQUIRE(hal::wait_until_idle(world.table, world.clock, 10 * kSecond).has_value());
  REQUIRE(world.rig.angle_deg() == Approx(0.0).margin(1e-9));
  world.rig.clear_log();
  REQUIRE(world.table.move_to(180.0).has_value());
  REQUIRE(hal::wait_until_idle(world.table, world.clock, 10 * kSecond).has_value());
  const auto& times = world.rig.step_times();
  REQUIRE(times.size() == 800);
  REQUIRE(world.rig.min_step_interval_ns() >= 250'000);  // never above max_step_rate_hz
  const auto gap = [&](std::size_t i) { return times[i + 1] - times[i]; };
  REQUIRE(gap(0) > gap(20));    // accelerating
  REQUIRE(gap(20) > gap(200));  // ... up to the cruise rate
  REQUIRE(gap(400) == Approx(250'000).epsilon(0.01));
  REQUIRE(gap(798) > gap(600));  // decelerating
  REQUIRE(world.rig.dir_setup_violations() == 0);
  REQUIRE(world.rig.steps_while_disabled() == 0);
  REQUIRE(world.table.counters().late_steps == 0);
  REQUIRE(world.rig.angle_deg() == Approx(180.0));
}

TEST_CASE("Moves stay within 0-360 deg: 350 -> 10 goes back through 180") {
  World world;
  REQUIRE(world.table.home().has_value());
  REQUIRE(hal::wait_until_idle(world.table, world.clock, 10 * kSecond).has_value());
  REQUIRE(world.table.move_to(350.0).has_value());
  REQUIRE(hal::wait_until_idle(world.table, world.clock, 10 * kSecond).has_value());
  const std::int64_t before = world.rig.steps();
  REQUIRE(world.table.move_to(10.0).has_value());
  REQUIRE(hal::wait_until_idle(world.table, world.clock, 10 * kSecond).has_value());
  REQUIRE(world.rig.steps() - before ==
          std::llround(350.0 / 360 * 1600) - std::llround(10.0 / 360 * 1600));
  REQUIRE(world.table.status().position_deg == Approx(10.0).margin(0.23));
}

TEST_CASE("Homing from on the switch backs off, then finds the activating edge") {
  World world(359.0);  // inside [357, 360]: the switch is pressed at power-up
  REQUIRE(world.rig.home().get().value());
  REQUIRE(world.table.home().has_value());
  REQUIRE(hal::wait_until_idle(world.table, world.clock, 10 * kSecond).has_value());
  REQUIRE(world.rig.angle_deg() == Approx(0.0).margin(1e-9));
  REQUIRE(world.table.status().position_deg == Approx(0.0).margin(1e-9));
  REQUIRE(world.table.counters().home_events >= 2);
}

TEST_CASE("Missed home: the switch never triggers within max travel -> fault") {
  World world;
  world.rig.set_switch_broken(true);
  REQUIRE(world.table.home().has_value());
  const auto result = hal::wait_until_idle(world.table, world.clock, 60 * kSecond);
  REQUIRE(result.error() == hal::Error::fault);
  REQUIRE(world.table.status().state == hal::TurntableState::fault);
  REQUIRE(world.table.counters().missed_home == 1);
  // max_home_travel_deg = 380 of 1600 steps per revolution.
  REQUIRE(world.rig.steps() == static_cast<std::int64_t>(std::ceil(380.0 / 360.0 * 1600)));
  REQUIRE(world.table.move_to(90.0).error() == hal::Error::not_ready);
}

TEST_CASE("Homing that takes longer than home_timeout_s times out") {
  auto config = table_config();
  config.homing_step_rate_hz = 50.0;  // 1600 steps at 50 Hz: 32 s
  config.home_timeout_s = 2.0;
  World world(123.0, config);
  REQUIRE(world.table.home().has_value());
  const std::uint64_t start = world.clock.now_ns();
  REQUIRE(hal::wait_until_idle(world.table, world.clock, 60 * kSecond).error() ==
          hal::Error::timeout);
  REQUIRE(world.clock.now_ns() - start <= 2 * kSecond + 30'000'000);
  REQUIRE(world.table.counters().timeouts == 1);
}

TEST_CASE("A failing line faults the operation with io_error, stop ends a move") {
  World world;
  REQUIRE(world.table.home().has_value());
  REQUIRE(hal::wait_until_idle(world.table, world.clock, 10 * kSecond).has_value());
  REQUIRE(world.table.move_to(90.0).has_value());
  world.clock.advance_ns(5'000'000);
  REQUIRE(world.table.service(world.clock.now_ns()).has_value());
  REQUIRE(world.table.stop().has_value());
  REQUIRE(world.table.status().state == hal::TurntableState::idle);
  const std::int64_t steps = world.rig.steps();
  world.clock.advance_ns(5'000'000);
  REQUIRE(world.table.service(world.clock.now_ns()).has_value());
  REQUIRE(world.rig.steps() == steps);
  REQUIRE(world.table.status().position_deg == Approx(world.rig.angle_deg()));
  world.rig.step().fail_from_now(true);
  REQUIRE(world.table.move_to(200.0).has_value());
  REQUIRE(hal::wait_until_idle(world.table, world.clock, 10 * kSecond).error() ==
          hal::Error::io_error);
  REQUIRE(world.table.counters().line_errors == 1);
}

TEST_CASE("Step/dir config errors name the key, libgpiod reports missing chips") {
  auto config = table_config();
  config.max_step_rate_hz = 0;
  REQUIRE(config.invalid_field() == "max_step_rate_hz");
  config = table_config();
  config.homing_step_rate_hz = 10'000;
  REQUIRE(config.invalid_field() == "homing_step_rate_hz");
  config = table_config();
  config.home_line.clear();
  REQUIRE(config.invalid_field() == "home_line");
  sim::SimClock clock;
  REQUIRE(gpio::StepDirTurntable::open_gpiod(config, clock).error() ==
          hal::Error::invalid_argument);
  if (!gpio::gpio_chips_present()) {
    REQUIRE(gpio::GpiodChip::open("").error() == hal::Error::device_not_found);
    REQUIRE(gpio::GpiodChip::open("no-such-chip-label").error() == hal::Error::device_not_found);
    REQUIRE(gpio::StepDirTurntable::open_gpiod(table_config(), clock).error() ==
            hal::Error::device_not_found);
  } else {
    REQUIRE(gpio::GpiodChip::open("no-such-chip-label").error() == hal::Error::device_not_found);
  }
}

TEST_CASE("Step/dir: servicing a move allocates nothing") {
  World world;
  REQUIRE(world.table.home().has_value());
  REQUIRE(hal::wait_until_idle(world.table, world.clock, 10 * kSecond).has_value());
  bool idle = false;
  MARVEL_REQUIRE_NO_ALLOCATIONS({
    if (world.table.move_to(300.0)) {
      for (int i = 0; i < 20000 && !idle; ++i) {
        world.clock.advance_ns(1'000'000);
        idle = world.table.service(world.clock.now_ns()).has_value() &&
               world.table.status().state == hal::TurntableState::idle;
      }
    }
  });
  REQUIRE(idle);
}
