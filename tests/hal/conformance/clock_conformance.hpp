// HAL conformance suite for hal::Clock, run against every clock implementation.
#pragma once

#include <catch2/catch.hpp>

#include <cstdint>
#include <memory>

#include "marvel/hal/clock.hpp"

namespace marvel::conformance {

/// Checks the Clock contract on clocks made by `make` (returns std::unique_ptr<hal::Clock>).
template <class Factory>
void clock_suite(Factory make) {
  SECTION("clock: now_ns never decreases") {
    auto clock = make();
    std::uint64_t previous = clock->now_ns();
    for (int i = 0; i < 10000; ++i) {
      const std::uint64_t now = clock->now_ns();
      REQUIRE(now >= previous);
      previous = now;
    }
  }
  SECTION("clock: sleeping until a past deadline returns and time still advances monotonically") {
    auto clock = make();
    const std::uint64_t before = clock->now_ns();
    clock->sleep_until_ns(before > 1000 ? before - 1000 : 0);
    REQUIRE(clock->now_ns() >= before);
  }
  SECTION("clock: sleeping until a future deadline reaches it") {
    auto clock = make();
    const std::uint64_t deadline = clock->now_ns() + 2'000'000;  // 2 ms
    clock->sleep_until_ns(deadline);
    REQUIRE(clock->now_ns() >= deadline);
  }
}

}  // namespace marvel::conformance
