// Tests of the per-stage perf counters and the capacity profiles.
#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "marvel/core/arena.hpp"
#include "marvel/core/capacity.hpp"
#include "marvel/core/perf.hpp"

using namespace marvel::core;

TEST_CASE("perf counters keep min, mean, max and budget overruns per stage") {
  PerfCounters perf;
  perf.set_budget(Stage::edges, 100);
  for (std::uint64_t t : {50u, 150u, 100u, 300u}) perf.record(Stage::edges, t);
  perf.record(Stage::recognition, 10);
  const StageStats& e = perf.stats(Stage::edges);
  REQUIRE(e.samples == 4);
  REQUIRE(e.min_ns == 50);
  REQUIRE(e.max_ns == 300);
  REQUIRE(e.mean_ns() == 150);
  REQUIRE(e.last_ns == 300);
  REQUIRE(e.overruns == 2);                               // 150 and 300; 100 is within budget
  REQUIRE(perf.stats(Stage::recognition).overruns == 0);  // no budget set
  REQUIRE(perf.total_overruns() == 2);
  perf.reset_samples();
  REQUIRE(perf.stats(Stage::edges).samples == 0);
  REQUIRE(perf.stats(Stage::edges).budget_ns == 100);
  REQUIRE(perf.stats(Stage::edges).mean_ns() == 0);
}

TEST_CASE("stage names round-trip and are unique") {
  std::set<std::string> names;
  for (std::size_t i = 0; i < kStageCount; ++i) {
    const auto stage = static_cast<Stage>(i);
    REQUIRE(stage_from_name(to_string(stage)) == stage);
    names.emplace(to_string(stage));
  }
  REQUIRE(names.size() == kStageCount);
  REQUIRE_FALSE(stage_from_name("warp_drive").has_value());
}

TEST_CASE("capacity profiles are found by name and their arenas have the profile's size") {
  REQUIRE(find_capacity_profile("thesis-288x227").value() == &profiles::thesis_288x227);
  REQUIRE(find_capacity_profile("vga-640x480").value() == &profiles::vga_640x480);
  REQUIRE(find_capacity_profile("nope").error() == Error::not_found);
  // At least the captured pair and the matcher's five float planes of the maximum image size.
  constexpr std::size_t px = 288u * 227u;
  STATIC_REQUIRE(kArenaBytes<profiles::thesis_288x227> >= 2 * px + 5 * px * sizeof(float));
  STATIC_REQUIRE(kArenaBytes<profiles::vga_640x480> > kArenaBytes<profiles::thesis_288x227>);
  for (const CapacityProfile* p : kCapacityProfiles) {
    INFO(p->name);
    REQUIRE(p->max_image_width > 0);
    REQUIRE(p->max_views >= 18);  // both thesis acquisition modes fit
    REQUIRE(p->edge_scales >= 3);
  }
}

TEST_CASE("core error names are distinct") {
  std::set<std::string> names;
  for (int e = 0; e <= static_cast<int>(Error::not_converged); ++e) {
    names.emplace(to_string(static_cast<Error>(e)));
  }
  REQUIRE(names.size() == static_cast<std::size_t>(Error::not_converged) + 1);
  REQUIRE(names.count("unknown") == 0);
}
