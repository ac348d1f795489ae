// Tests of the floor data set (4.2-4.4): grid squares at several sizes, duplicates, spreading.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "marvel/core/features/floor_grid.hpp"
#include "thesis_rig.hpp"

using namespace marvel::core;
using namespace marvel::core::features;
using marvel::test::mm;
using marvel::test::thesis_rig;

namespace {

// A vertical edge whose midpoint is at floor position (x_ft, y_ft), 3 ft high, seen by the
// thesis rig from the origin.
VerticalEdge edge_at(double x_ft, double y_ft) {
  VerticalEdge e;
  e.midpoint = {mm(x_ft), mm(y_ft), mm(3.0)};
  e.bottom = {mm(x_ft), mm(y_ft), mm(1.5)};
  e.top = {mm(x_ft), mm(y_ft), mm(4.5)};
  // The disparity a point at this range has (the rig looks along the bearing of the point).
  const double range_mm = std::hypot(mm(x_ft), mm(y_ft));
  const auto m = project(thesis_rig(), {0.0, range_mm, mm(3.0)});
  e.midpoint_disparity_px = m->disparity_px;
  return e;
}

struct Grid {
  FloorGridStats stats;
  std::vector<DataPoint> points;
  std::uint32_t dropped = 0;
};

Grid build(const std::vector<VerticalEdge>& edges, const FloorGridParams& params,
           std::size_t capacity = 256, std::size_t scratch_size = 4096) {
  std::vector<GridCell> scratch(scratch_size);
  std::vector<DataPoint> storage(capacity);
  Bounded<DataPoint> out(storage);
  const auto stats = build_floor_data_set(edges, params, scratch, out);
  REQUIRE(stats.has_value());
  return {*stats, std::vector<DataPoint>(out.begin(), out.end()), out.dropped()};
}

double expected_centre(double v_ft, double g) { return (std::floor(v_ft / g) + 0.5) * g; }

}  // namespace

TEST_CASE("floor grid: midpoints mark the squares that contain them, at 0.5, 1, 2 and 3 ft") {
  const std::vector<std::array<double, 2>> where{{0.3, 4.2},   {-2.7, 7.9},   {5.1, -3.3},
                                                 {-0.1, -0.1}, {9.99, 12.01}, {-6.4, 2.5}};
  for (double g : {0.5, 1.0, 2.0, 3.0}) {
    CAPTURE(g);
    std::vector<VerticalEdge> edges;
    for (const auto& w : where) edges.push_back(edge_at(w[0], w[1]));
    FloorGridParams p;
    p.grid_size_ft = g;
    const Grid grid = build(edges, p);
    // Expected squares, computed independently and sorted by (row, column).
    std::vector<std::array<double, 2>> expected;
    for (const auto& w : where)
      expected.push_back({expected_centre(w[0], g), expected_centre(w[1], g)});
    std::sort(expected.begin(), expected.end(), [](const auto& a, const auto& b) {
      return a[1] < b[1] || (a[1] == b[1] && a[0] < b[0]);
    });
    expected.erase(std::unique(expected.begin(), expected.end()), expected.end());
    REQUIRE(grid.points.size() == expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
      CHECK(grid.points[i].x_ft == Approx(expected[i][0]));
      CHECK(grid.points[i].y_ft == Approx(expected[i][1]));
      CHECK(grid.points[i].weight == 1.0);
    }
    CHECK(grid.stats.grid_size_ft == g);
    CHECK(grid.stats.features == where.size());
  }
}

TEST_CASE("floor grid: a square hit by several edges is marked once, with weight one") {
  std::vector<VerticalEdge> edges{edge_at(2.1, 5.2), edge_at(2.9, 5.8), edge_at(2.6, 5.1),
                                  edge_at(-3.5, 5.5)};
  const Grid one = build(edges, {});
  REQUIRE(one.points.size() == 2);
  CHECK(one.points[0].x_ft == -3.5);
  CHECK(one.points[1].x_ft == 2.5);
  CHECK(one.points[1].y_ft == 5.5);
  CHECK(one.points[1].weight == 1.0);
  CHECK(one.stats.duplicates == 2);
  // At 0.5 ft the three separate again (2.1/5.2, 2.9/5.8 and 2.6/5.1 are in different squares).
  FloorGridParams half;
  half.grid_size_ft = 0.5;
  CHECK(build(edges, half).points.size() == 4);
}

TEST_CASE("floor grid: the output does not depend on the input order") {
  std::vector<VerticalEdge> edges;
  for (int i = 0; i < 40; ++i) edges.push_back(edge_at(0.37 * i - 7.0, 11.0 - 0.53 * i));
  const Grid a = build(edges, {});
  std::reverse(edges.begin(), edges.end());
  std::rotate(edges.begin(), edges.begin() + 13, edges.end());
  const Grid b = build(edges, {});
  REQUIRE(a.points.size() == b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    CHECK(a.points[i].x_ft == b.points[i].x_ft);
    CHECK(a.points[i].y_ft == b.points[i].y_ft);
  }
}

TEST_CASE("floor grid: far features are spread along the ray with total weight one") {
  FloorGridParams p;
  p.spread_uncertain_features = true;
  SECTION("a 20 ft feature at 1 ft squares") {
    const Grid g = build({edge_at(3.0, 20.0)}, p);
    CHECK(g.stats.features_spread == 1);
    REQUIRE(g.points.size() > 3);
    double total = 0.0;
    for (const DataPoint& d : g.points) {
      total += d.weight;
      CHECK(d.weight > 0.0);
      CHECK(d.weight < 1.0);
      // Every square lies near the viewing ray through (3, 20).
      CHECK(std::abs(d.x_ft * 20.0 - d.y_ft * 3.0) / std::hypot(3.0, 20.0) < 1.0);
    }
    CHECK(total == Approx(1.0).epsilon(1e-12));
    // The squares span the depth bounds of disparity +-1 px (about 16.7 to 24.8 ft here).
    CHECK(g.points.front().y_ft < 18.0);
    CHECK(g.points.back().y_ft > 23.0);
  }
  SECTION("a near feature is not spread") {
    const Grid g = build({edge_at(1.0, 5.0)}, p);
    CHECK(g.stats.features_spread == 0);
    REQUIRE(g.points.size() == 1);
    CHECK(g.points[0].weight == 1.0);
  }
  SECTION("at 3 ft squares a 12 ft feature is not spread, a 25 ft one is") {
    p.grid_size_ft = 3.0;
    const Grid g = build({edge_at(0.5, 12.0), edge_at(0.5, 25.0)}, p);
    CHECK(g.stats.features_spread == 1);
    double total = 0.0;
    for (const DataPoint& d : g.points) total += d.weight;
    CHECK(total == Approx(2.0).epsilon(1e-12));
  }
  SECTION("a spread square also hit by a certain feature gets weight one, not a sum") {
    const Grid lone = build({edge_at(3.0, 20.0)}, p);
    VerticalEdge certain = edge_at(3.0, 20.0);
    certain.midpoint_disparity_px = 1000.0;  // no depth uncertainty: one square
    const Grid both = build({edge_at(3.0, 20.0), certain}, p);
    REQUIRE(both.points.size() == lone.points.size());
    int ones = 0;
    for (std::size_t i = 0; i < lone.points.size(); ++i) {
      if (both.points[i].weight == 1.0) {
        ++ones;
        CHECK(both.points[i].x_ft == 3.5);
        CHECK(both.points[i].y_ft == 20.5);
      } else {
        CHECK(both.points[i].weight == lone.points[i].weight);
      }
    }
    CHECK(ones == 1);
  }
}

TEST_CASE("floor grid: overflow of the output and the scratch is counted") {
  std::vector<VerticalEdge> edges;
  for (int i = 0; i < 30; ++i) edges.push_back(edge_at(2.0 * i, 3.0));
  const Grid small_out = build(edges, {}, 10);
  CHECK(small_out.points.size() == 10);
  CHECK(small_out.dropped == 20);
  const Grid small_scratch = build(edges, {}, 256, 12);
  CHECK(small_scratch.points.size() == 12);
  CHECK(small_scratch.stats.cells_dropped == 18);
}

TEST_CASE("floor grid: non-finite midpoints are ignored and counted, bad sizes are errors") {
  std::vector<VerticalEdge> edges{edge_at(1.0, 2.0), edge_at(1.0, 2.0), edge_at(4.0, 4.0)};
  edges[1].midpoint.x_mm = std::numeric_limits<double>::quiet_NaN();
  edges[2].midpoint.y_mm = std::numeric_limits<double>::infinity();
  const Grid g = build(edges, {});
  CHECK(g.points.size() == 1);
  CHECK(g.stats.features_invalid == 2);
  std::vector<GridCell> scratch(8);
  std::vector<DataPoint> storage(8);
  Bounded<DataPoint> out(storage);
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), 1000.0}) {
    FloorGridParams p;
    p.grid_size_ft = bad;
    CHECK(build_floor_data_set(edges, p, scratch, out).error() == Error::invalid_argument);
  }
  FloorGridParams p;
  p.spread_uncertain_features = true;
  p.spread_samples = kMaxSpreadSamples + 1;
  CHECK(build_floor_data_set(edges, p, scratch, out).error() == Error::invalid_argument);
}
