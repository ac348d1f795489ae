// HAL conformance suite for hal::Turntable, run against every turntable implementation.
#pragma once

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "marvel/hal/clock.hpp"
#include "marvel/hal/turntable.hpp"
#include "marvel/hal/turntable_wait.hpp"

namespace marvel::conformance {

/// `make` returns a struct with `turntable` (unique_ptr<hal::Turntable>, not yet homed) and
/// `clock` (the hal::Clock it is serviced with, a pointer). `accuracy_deg` is the
/// implementation's positioning accuracy; `timeout_ns` bounds one home or move.
template <class Factory>
void turntable_suite(Factory make, double accuracy_deg, std::uint64_t timeout_ns) {
  const auto angle_error = [](double a, double b) {
    double d = std::fmod(std::fabs(a - b), 360.0);
    return d > 180.0 ? 360.0 - d : d;
  };
  SECTION("turntable: moving before homing is not_ready") {
    auto rig = make();
    REQUIRE(rig.turntable->status().state == hal::TurntableState::unhomed);
    REQUIRE(rig.turntable->move_to(45.0).error() == hal::Error::not_ready);
  }
  SECTION("turntable: homes to 0, then visits the 8 thesis views at 45 degrees") {
    auto rig = make();
    REQUIRE(rig.turntable->home().has_value());
    REQUIRE(hal::wait_until_idle(*rig.turntable, *rig.clock, timeout_ns).has_value());
    REQUIRE(angle_error(rig.turntable->status().position_deg, 0.0) <= accuracy_deg);
    for (int view = 1; view < 8; ++view) {
      const double target = 45.0 * view;
      REQUIRE(rig.turntable->move_to(target).has_value());
      REQUIRE(hal::wait_until_idle(*rig.turntable, *rig.clock, timeout_ns).has_value());
      INFO("view " << view);
      REQUIRE(angle_error(rig.turntable->status().position_deg, target) <= accuracy_deg);
    }
  }
  SECTION("turntable: angles are taken modulo 360 and positions read in [0, 360)") {
    auto rig = make();
    REQUIRE(rig.turntable->home().has_value());
    REQUIRE(hal::wait_until_idle(*rig.turntable, *rig.clock, timeout_ns).has_value());
    REQUIRE(rig.turntable->move_to(360.0 + 90.0).has_value());
    REQUIRE(hal::wait_until_idle(*rig.turntable, *rig.clock, timeout_ns).has_value());
    const double position = rig.turntable->status().position_deg;
    REQUIRE(position >= 0.0);
    REQUIRE(position < 360.0);
    REQUIRE(angle_error(position, 90.0) <= accuracy_deg);
  }
  SECTION("turntable: non-finite targets are invalid") {
    auto rig = make();
    REQUIRE(rig.turntable->home().has_value());
    REQUIRE(hal::wait_until_idle(*rig.turntable, *rig.clock, timeout_ns).has_value());
    REQUIRE(rig.turntable->move_to(std::numeric_limits<double>::quiet_NaN()).error() ==
            hal::Error::invalid_argument);
    REQUIRE(rig.turntable->move_to(std::numeric_limits<double>::infinity()).error() ==
            hal::Error::invalid_argument);
  }
  SECTION("turntable: stop ends a move") {
    auto rig = make();
    REQUIRE(rig.turntable->home().has_value());
    REQUIRE(hal::wait_until_idle(*rig.turntable, *rig.clock, timeout_ns).has_value());
    REQUIRE(rig.turntable->move_to(180.0).has_value());
    REQUIRE(rig.turntable->stop().has_value());
    REQUIRE(rig.turntable->service(rig.clock->now_ns()).has_value());
    REQUIRE(rig.turntable->status().state != hal::TurntableState::moving);
  }
}

}  // namespace marvel::conformance
