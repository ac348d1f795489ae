// HAL conformance suite for hal::Odometry, run against every odometry implementation.
#pragma once

#include <catch2/catch.hpp>

#include <cmath>

#include "marvel/hal/odometry.hpp"

namespace marvel::conformance {

/// `make` returns a struct with `odometry` (unique_ptr<hal::Odometry>, producing data) and a
/// callable `step()` that lets time/motion advance between reads.
template <class Factory>
void odometry_suite(Factory make) {
  SECTION("odometry: timestamps never go backwards and values are finite") {
    auto rig = make();
    std::uint64_t last = 0;
    for (int i = 0; i < 20; ++i) {
      rig.step();
      const auto sample = rig.odometry->read();
      REQUIRE(sample.has_value());
      REQUIRE(sample->timestamp_ns >= last);
      REQUIRE(std::isfinite(sample->pose.x_m));
      REQUIRE(std::isfinite(sample->pose.y_m));
      REQUIRE(std::isfinite(sample->pose.theta_rad));
      last = sample->timestamp_ns;
    }
  }
  SECTION("odometry: increments compose to the pose change") {
    auto rig = make();
    rig.step();
    auto start = rig.odometry->read();
    REQUIRE(start.has_value());
    hal::Pose2 composed = start->pose;
    for (int i = 0; i < 10; ++i) {
      rig.step();
      const auto s = rig.odometry->read();
      REQUIRE(s.has_value());
      const double c = std::cos(composed.theta_rad), sn = std::sin(composed.theta_rad);
      composed.x_m += c * s->increment.x_m - sn * s->increment.y_m;
      composed.y_m += sn * s->increment.x_m + c * s->increment.y_m;
      composed.theta_rad += s->increment.theta_rad;
      REQUIRE(composed.x_m == Approx(s->pose.x_m).margin(1e-6));
      REQUIRE(composed.y_m == Approx(s->pose.y_m).margin(1e-6));
      REQUIRE(std::remainder(composed.theta_rad - s->pose.theta_rad, 2 * M_PI) ==
              Approx(0.0).margin(1e-6));
    }
  }
  SECTION("odometry: reset puts the pose at the origin") {
    auto rig = make();
    for (int i = 0; i < 5; ++i) rig.step();
    REQUIRE(rig.odometry->read().has_value());
    const auto reset = rig.odometry->reset();
    if (!reset.has_value()) {
      REQUIRE(reset.error() == hal::Error::not_supported);
      return;
    }
    const auto s = rig.odometry->read();
    REQUIRE(s.has_value());
    REQUIRE(std::hypot(s->pose.x_m, s->pose.y_m) < 1e-9);
    REQUIRE(std::fabs(s->pose.theta_rad) < 1e-9);
  }
}

}  // namespace marvel::conformance
