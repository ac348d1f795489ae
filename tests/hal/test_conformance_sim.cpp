// Runs the HAL conformance suites against the simulated devices and the test fakes.
#include <catch2/catch.hpp>

#include <memory>

#include "conformance/clock_conformance.hpp"
#include "conformance/console_link_conformance.hpp"
#include "conformance/odometry_conformance.hpp"
#include "conformance/stereo_camera_conformance.hpp"
#include "conformance/storage_conformance.hpp"
#include "conformance/turntable_conformance.hpp"
#include "fake_devices.hpp"
#include "marvel/hal/stage_timer.hpp"
#include "marvel/sim/memory_console_link.hpp"
#include "marvel/sim/memory_storage.hpp"
#include "marvel/sim/sim_clock.hpp"

using namespace marvel;

TEST_CASE("SimClock conforms to hal::Clock") {
  conformance::clock_suite([] { return std::make_unique<sim::SimClock>(123); });
}

TEST_CASE("MemoryStorage conforms to hal::Storage") {
  conformance::storage_suite([] { return std::make_unique<sim::MemoryStorage>(); });
}

TEST_CASE("MemoryStorage faults keep the old blob whole") {
  sim::MemoryStorage store;
  const auto v1 = conformance::bytes_of("version one");
  REQUIRE(store.replace("db", v1).has_value());
  store.lose_power_during_next_replace();
  REQUIRE(store.replace("db", conformance::bytes_of("version two, longer")).error() ==
          hal::Error::io_error);
  std::vector<std::byte> out(64);
  out.resize(store.read("db", out).value());
  REQUIRE(out == v1);
  store.fail_next_replace(hal::Error::no_space);
  REQUIRE(store.replace("db", conformance::bytes_of("x")).error() == hal::Error::no_space);
  sim::MemoryStorage tiny(4);
  REQUIRE(tiny.replace("a", conformance::bytes_of("12345")).error() == hal::Error::no_space);
}

namespace {
struct MemoryPair {
  std::unique_ptr<sim::MemoryConsoleLink> a, b;
  void close_a() { a->close(); }
};
}  // namespace

TEST_CASE("MemoryConsoleLink conforms to hal::ConsoleLink") {
  conformance::console_link_suite([] {
    auto pair = sim::make_memory_console_pair(64);
    return MemoryPair{std::move(pair.a), std::move(pair.b)};
  });
}

TEST_CASE("FakeStereoCamera conforms to hal::StereoCamera") {
  sim::SimClock clock;
  conformance::stereo_camera_suite([&] {
    return std::make_unique<fakes::FakeStereoCamera>(clock, core::ImageSize{64, 48});
  });
}

namespace {
struct TurntableRig {
  std::unique_ptr<sim::SimClock> owned_clock = std::make_unique<sim::SimClock>();
  sim::SimClock* clock = owned_clock.get();
  std::unique_ptr<fakes::FakeTurntable> turntable;
};
}  // namespace

TEST_CASE("FakeTurntable conforms to hal::Turntable") {
  conformance::turntable_suite(
      [] {
        TurntableRig rig;
        rig.turntable = std::make_unique<fakes::FakeTurntable>(90.0, 200.0);
        return rig;
      },
      1e-9, 10'000'000'000);
}

TEST_CASE("wait_until_idle gives the turntable's fault, or timeout, within its bound") {
  sim::SimClock clock;
  fakes::FakeTurntable broken(90.0, 10.0, 5'000'000'000);
  broken.never_find_home();
  REQUIRE(broken.home().has_value());
  const auto result = hal::wait_until_idle(broken, clock, 60'000'000'000);
  REQUIRE_FALSE(result.has_value());
  REQUIRE(result.error() == hal::Error::timeout);
  REQUIRE(broken.status().state == hal::TurntableState::fault);
  REQUIRE(clock.now_ns() <= 6'000'000'000);

  fakes::FakeTurntable slow(1.0, 180.0);
  REQUIRE(slow.home().has_value());
  const std::uint64_t start = clock.now_ns();
  REQUIRE(hal::wait_until_idle(slow, clock, 2'000'000'000).error() == hal::Error::timeout);
  REQUIRE(clock.now_ns() - start <= 2'001'000'000);
  REQUIRE(hal::wait_until_idle(slow, clock, 1, 0).error() == hal::Error::invalid_argument);
}

namespace {
struct OdometryRig {
  std::unique_ptr<fakes::FakeOdometry> odometry;
  void step() { odometry->step(); }
};
}  // namespace

TEST_CASE("FakeOdometry conforms to hal::Odometry") {
  conformance::odometry_suite(
      [] { return OdometryRig{std::make_unique<fakes::FakeOdometry>(0.05, 0.03)}; });
}

TEST_CASE("StageTimer records the clock time of its scope into the perf counters") {
  sim::SimClock clock(1000);
  core::PerfCounters perf;
  perf.set_budget(core::Stage::matching, 5'000'000);
  {
    hal::StageTimer timer(perf, core::Stage::matching, clock);
    clock.advance_ns(3'000'000);
  }
  {
    hal::StageTimer timer(perf, core::Stage::matching, clock);
    clock.advance_ns(7'000'000);
  }
  const core::StageStats& s = perf.stats(core::Stage::matching);
  REQUIRE(s.samples == 2);
  REQUIRE(s.min_ns == 3'000'000);
  REQUIRE(s.max_ns == 7'000'000);
  REQUIRE(s.mean_ns() == 5'000'000);
  REQUIRE(s.overruns == 1);
}
