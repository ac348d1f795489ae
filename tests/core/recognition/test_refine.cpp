// Tests of the least-squares refinement (thesis 5.2, App. A): exact recovery, noise and
// outliers, each stopping rule, early rejection, the radius schedule, the point index.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "marvel/core/recognition/point_index.hpp"
#include "marvel/core/recognition/refine.hpp"
#include "recognition_fixtures.hpp"

using namespace marvel::core::recognition;
using marvel::test::angle_gap;
using marvel::test::deg;
using marvel::test::plane_points;
using marvel::test::recognition_workspace;

namespace {

// An index over `points` in the workspace's data storage.
PointIndex index_of(const std::vector<PlanePoint>& points, double cell_ft = 3.0) {
  auto& ws = recognition_workspace();
  PointIndex index;
  REQUIRE(index.build(points, cell_ft, ws.data_cells, ws.data_points).has_value());
  return index;
}

// Scattered model points at least `spacing_ft` apart in a room-sized box (24 x 18 ft).
std::vector<PlanePoint> scattered(int n, std::uint32_t seed, double spacing_ft = 1.5) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-12.0, 12.0);
  std::uniform_real_distribution<double> y(-9.0, 9.0);
  std::vector<PlanePoint> out;
  for (int attempt = 0; attempt < 200000 && out.size() < static_cast<std::size_t>(n); ++attempt) {
    const PlanePoint p{x(rng), y(rng), 1.0, static_cast<std::uint32_t>(out.size())};
    bool ok = true;
    for (const PlanePoint& q : out) {
      ok = ok && std::hypot(p.x_ft - q.x_ft, p.y_ft - q.y_ft) >= spacing_ft;
    }
    if (ok) out.push_back(p);
  }
  REQUIRE(out.size() == static_cast<std::size_t>(n));
  return out;
}

std::vector<PlanePoint> transformed(const std::vector<PlanePoint>& in, const Transform2& t) {
  std::vector<PlanePoint> out;
  for (const PlanePoint& p : in) {
    const Point2 q = apply(t, {p.x_ft, p.y_ft});
    out.push_back({q.x_ft, q.y_ft, 1.0, static_cast<std::uint32_t>(out.size())});
  }
  return out;
}

double total_weight(const std::vector<PlanePoint>& model) {
  double w = 0.0;
  for (const PlanePoint& m : model) w += m.weight;
  return w;
}

}  // namespace

TEST_CASE("point index: nearest within the radius, ties to the lowest source, bounded cells") {
  const auto points = plane_points({{0.5, 0.5}, {2.5, 0.5}, {1.5, 1.5}, {40.5, 30.5}, {1.5, -0.5}});
  const PointIndex index = index_of(points, 1.0);
  CHECK(index.points().size() == 5);
  Nearest n = index.nearest(1.4, 1.4, 1.0);
  REQUIRE(n.found());
  CHECK(index.points()[n.slot].source == 2);
  CHECK(n.distance2_ft2 == Approx(0.02));
  // (1.5, 0.5) is 1 ft from (0.5, 0.5), (2.5, 0.5), (1.5, 1.5) and (1.5, -0.5): lowest source.
  n = index.nearest(1.5, 0.5, 1.0);
  REQUIRE(n.found());
  CHECK(index.points()[n.slot].source == 0);
  CHECK(n.distance2_ft2 == 1.0);  // the radius is inclusive
  CHECK_FALSE(index.nearest(1.5, 0.5, 0.99).found());
  CHECK_FALSE(index.nearest(20.0, 20.0, 3.0).found());
  CHECK_FALSE(index.nearest(std::nan(""), 0.0, 3.0).found());
  CHECK(index.points()[index.nearest(41.0, 31.0, 1.0).slot].source == 3);
  // Against a brute-force scan on a random cloud.
  const auto cloud = scattered(150, 11, 0.5);
  const PointIndex big = index_of(cloud, 3.0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> q(-12.0, 12.0);
  for (int k = 0; k < 500; ++k) {
    const double x = q(rng);
    const double y = q(rng);
    double best = 4.0;
    std::uint32_t who = Nearest::kNone;
    for (const PlanePoint& p : cloud) {
      const double d2 = (p.x_ft - x) * (p.x_ft - x) + (p.y_ft - y) * (p.y_ft - y);
      if (d2 <= best) {
        if (d2 < best || who == Nearest::kNone || p.source < who) who = p.source;
        best = d2;
      }
    }
    const Nearest got = big.nearest(x, y, 2.0);
    CHECK(got.found() == (who != Nearest::kNone));
    if (got.found() && who != Nearest::kNone) CHECK(big.points()[got.slot].source == who);
  }
  // A set wider than the cell table gets larger cells (never more than 64 per side).
  const PointIndex wide = index_of(plane_points({{0.0, 0.0}, {1000.0, 5.0}}), 1.0);
  CHECK(wide.columns() <= kIndexMaxCellsPerSide);
  CHECK(wide.cell_ft() > 1.0);
  CHECK(wide.nearest(999.5, 5.0, 1.0).found());
}

TEST_CASE("point index: radius tables answer exactly as the cell scan and a brute-force scan") {
  auto& ws = recognition_workspace();
  const RadiusTableStorage storage{ws.radius_cells, ws.radius_slots};
  std::mt19937 rng(17);
  // Clouds on a 0.5 ft lattice (many equal distances: the tie rule is exercised), scattered
  // clouds far from the origin, and a set wider than the table's 64 cells.
  for (int trial = 0; trial < 12; ++trial) {
    const double offset = trial % 3 == 2 ? 1.0e5 : 0.0;
    const double width = trial == 11 ? 400.0 : 30.0;
    std::uniform_int_distribution<int> lattice(0, static_cast<int>(width * 2.0));
    std::uniform_real_distribution<double> anywhere(0.0, width);
    std::vector<PlanePoint> points;
    for (std::uint32_t i = 0; i < 150; ++i) {
      const bool on_lattice = trial % 2 == 0;
      const double x = on_lattice ? 0.5 * lattice(rng) : anywhere(rng);
      const double y = on_lattice ? 0.5 * lattice(rng) : anywhere(rng);
      points.push_back({x + offset, y - offset, 1.0, i});
    }
    if (trial == 4) points.resize(1);
    PointIndex scan;
    REQUIRE(scan.build(points, 3.0, ws.model_cells, ws.model_points).has_value());
    PointIndex tabled;
    REQUIRE(tabled.build(points, 3.0, ws.data_cells, ws.data_points).has_value());
    const std::vector<double> radii{3.0, 2.0, 1.0, 1.0, 0.5};
    CHECK(tabled.add_radius_tables(radii, 1.0, storage) == 4);  // distinct radii
    CHECK(tabled.tables() == 4);
    CHECK(tabled.tables_dropped() == 0);
    std::uniform_real_distribution<double> q(-5.0, width + 5.0);
    std::uniform_int_distribution<int> pick(0, static_cast<int>(points.size()) - 1);
    int compared = 0;
    for (int k = 0; k < 3000; ++k) {
      // Random positions, lattice positions (exact ties) and positions at a point +- a radius.
      double x = q(rng) + offset;
      double y = q(rng) - offset;
      if (k % 3 == 1) {
        x = 0.5 * lattice(rng) + offset;
        y = 0.5 * lattice(rng) - offset;
      } else if (k % 3 == 2) {
        const PlanePoint& p = points[static_cast<std::size_t>(pick(rng))];
        x = p.x_ft + radii[static_cast<std::size_t>(k) % radii.size()];
        y = p.y_ft;
      }
      for (const double r : radii) {
        const Nearest a = scan.nearest(x, y, r);
        const Nearest b = tabled.nearest(x, y, r);
        std::uint32_t who = Nearest::kNone;
        double best = r * r;
        for (const PlanePoint& p : points) {
          const double dx = p.x_ft - x;
          const double dy = p.y_ft - y;
          const double d2 = dx * dx + dy * dy;
          if (d2 < best || (d2 == best && (who == Nearest::kNone || p.source < who))) {
            best = d2;
            who = p.source;
          }
        }
        REQUIRE(a.found() == (who != Nearest::kNone));
        REQUIRE(b.found() == a.found());
        if (!a.found()) continue;
        ++compared;
        CHECK(scan.points()[a.slot].source == who);
        CHECK(tabled.points()[b.slot].source == who);
        CHECK(b.distance2_ft2 == a.distance2_ft2);
      }
    }
    CHECK(compared > 0);
    CHECK_FALSE(tabled.nearest(std::nan(""), 0.0, 1.0).found());
    CHECK_FALSE(tabled.nearest(offset - 1.0e4, 0.0, 3.0).found());
  }
}

TEST_CASE("point index: radius tables that do not fit are dropped, the answers unchanged") {
  auto& ws = recognition_workspace();
  const auto cloud = scattered(120, 23, 0.5);
  PointIndex index;
  REQUIRE(index.build(cloud, 3.0, ws.data_cells, ws.data_points).has_value());
  const std::vector<double> radii{3.0, 1.0};
  // Room for the lists of radius 1 only (a point is a candidate of about 8 cells of 1 ft).
  const std::span<std::uint16_t> few(ws.radius_slots.data(), 12 * cloud.size());
  CHECK(index.add_radius_tables(radii, 1.0, {ws.radius_cells, few}) == 1);
  CHECK(index.tables_dropped() == 1);
  // No cell storage: no tables.
  CHECK(index.add_radius_tables(radii, 1.0, {{}, few}) == 0);
  CHECK(index.tables_dropped() == 2);
  CHECK(index.tables() == 0);
  REQUIRE(index.add_radius_tables(radii, 1.0, {ws.radius_cells, few}) == 1);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> q(-14.0, 14.0);
  for (int k = 0; k < 500; ++k) {
    const double x = q(rng);
    const double y = q(rng);
    for (const double r : radii) {
      std::uint32_t who = Nearest::kNone;
      double best = r * r;
      for (const PlanePoint& p : cloud) {
        const double d2 = (p.x_ft - x) * (p.x_ft - x) + (p.y_ft - y) * (p.y_ft - y);
        if (d2 < best || (d2 == best && (who == Nearest::kNone || p.source < who))) {
          best = d2;
          who = p.source;
        }
      }
      const Nearest got = index.nearest(x, y, r);
      REQUIRE(got.found() == (who != Nearest::kNone));
      if (got.found()) CHECK(index.points()[got.slot].source == who);
    }
  }
}

TEST_CASE("refinement: matches carried from a larger radius give the same refinement") {
  auto& ws = recognition_workspace();
  std::mt19937 rng(29);
  std::normal_distribution<double> noise(0.0, 0.2);
  RecognitionParams no_delta1;
  no_delta1.variance_small_squares2 = 0.0;
  for (const RecognitionParams& params : {RecognitionParams{}, no_delta1}) {
    for (std::uint32_t seed = 1; seed <= 6; ++seed) {
      const auto model = scattered(80, seed, 1.0);
      auto data = transformed(model, {2.0, -1.0, deg(20.0)});
      for (PlanePoint& p : data) {
        p.x_ft += noise(rng);
        p.y_ft += noise(rng);
      }
      data.resize(60);  // some model points unmatched
      PointIndex index = index_of(data);
      if (seed % 2 == 0) {  // half with the radius tables (as the recogniser's data index)
        const std::vector<double> radii{3.0, 2.0, 1.0};
        REQUIRE(index.add_radius_tables(radii, 1.0, {ws.radius_cells, ws.radius_slots}) == 3);
      }
      const Transform2 initial{2.4, -0.6, deg(16.0)};
      const Refinement plain = refine_alignment(model, total_weight(model), index, initial, params);
      const Refinement carried =
          refine_alignment(model, total_weight(model), index, initial, params, ws.refine_hits);
      REQUIRE(plain.pass_count == carried.pass_count);
      CHECK(plain.updates == carried.updates);
      CHECK(plain.model_to_data.x_ft == carried.model_to_data.x_ft);
      CHECK(plain.model_to_data.y_ft == carried.model_to_data.y_ft);
      CHECK(plain.model_to_data.theta_rad == carried.model_to_data.theta_rad);
      for (std::uint32_t k = 0; k < plain.pass_count; ++k) {
        CHECK(plain.passes[k].stop == carried.passes[k].stop);
        CHECK(plain.passes[k].sums.matched == carried.passes[k].sums.matched);
        CHECK(plain.passes[k].sums.weighted_sq == carried.passes[k].sums.weighted_sq);
        CHECK(plain.passes[k].variance_ft2 == carried.passes[k].variance_ft2);
      }
      CHECK(plain.passes[plain.pass_count - 1].sums.matched > 30);
    }
  }
}

TEST_CASE("least squares: a known rotation and translation is recovered exactly (noise-free)") {
  const auto model = scattered(60, 1);
  const Transform2 truth{2.5, -1.25, deg(23.0)};
  const PointIndex data = index_of(transformed(model, truth));
  RecognitionParams p;
  p.variance_small_squares2 = 0.0;  // iterate to convergence
  p.variance_change_squares2 = 0.0;
  const Transform2 initial{truth.x_ft + 0.6, truth.y_ft - 0.4, truth.theta_rad + deg(4.0)};
  const Refinement r = refine_alignment(model, total_weight(model), data, initial, p);
  CHECK_FALSE(r.rejected_early);
  CHECK(r.model_to_data.x_ft == Approx(truth.x_ft).margin(1e-9));
  CHECK(r.model_to_data.y_ft == Approx(truth.y_ft).margin(1e-9));
  CHECK(r.model_to_data.theta_rad == Approx(truth.theta_rad).margin(1e-11));
  REQUIRE(r.pass_count == 3);
  CHECK(r.passes[2].sums.matched == 60);
  CHECK(r.passes[2].variance_ft2 < 1e-18);

  // Near the answer one step is already close (Gauss-Newton about the operating point: the
  // error left is second order), and the step reports the matches it used.
  const Transform2 near{truth.x_ft + 0.2, truth.y_ft - 0.1, truth.theta_rad + deg(1.0)};
  Transform2 next;
  MatchSums sums;
  REQUIRE(least_squares_step(model, data, near, 1.0, next, sums));
  CHECK(sums.matched == 60);
  CHECK(std::hypot(next.x_ft - truth.x_ft, next.y_ft - truth.y_ft) < 0.02);
  CHECK(angle_gap(next.theta_rad, truth.theta_rad) < deg(0.1));
}

TEST_CASE("least squares: noise and outliers leave the transform within tolerance") {
  const auto model = scattered(80, 2);
  const Transform2 truth{-3.0, 4.0, deg(-140.0)};
  auto data_points = transformed(model, truth);
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (PlanePoint& d : data_points) {
    d.x_ft += noise(rng);
    d.y_ft += noise(rng);
  }
  // 10 % of the model is missing from the data, and 15 spurious data points are added.
  data_points.erase(data_points.begin(), data_points.begin() + 8);
  std::uniform_real_distribution<double> u(-12.0, 12.0);
  for (int k = 0; k < 15; ++k) {
    data_points.push_back({u(rng), u(rng), 1.0, static_cast<std::uint32_t>(data_points.size())});
  }
  for (std::uint32_t i = 0; i < data_points.size(); ++i) data_points[i].source = i;
  const PointIndex data = index_of(data_points);
  const RecognitionParams p;  // default stopping rules
  const Transform2 initial{truth.x_ft - 0.8, truth.y_ft + 0.5, truth.theta_rad - deg(5.0)};
  const Refinement r = refine_alignment(model, total_weight(model), data, initial, p);
  CHECK_FALSE(r.rejected_early);
  CHECK(std::hypot(r.model_to_data.x_ft - truth.x_ft, r.model_to_data.y_ft - truth.y_ft) < 0.1);
  CHECK(angle_gap(r.model_to_data.theta_rad, truth.theta_rad) < deg(0.75));
  CHECK(r.passes[2].sums.matched >= 70);
}

TEST_CASE("stopping: S^2 below delta_1 stops each radius after one update") {
  const auto model = scattered(40, 3);
  const Transform2 truth{1.0, 2.0, deg(10.0)};
  const PointIndex data = index_of(transformed(model, truth));
  RecognitionParams p;
  p.variance_small_squares2 = 1.0;  // the thesis' delta_1 = 1 ft^2 (the default)
  p.variance_change_squares2 = 0.1;
  const Refinement r = refine_alignment(model, total_weight(model), data, {1.3, 1.8, deg(12.0)}, p);
  REQUIRE(r.pass_count == 3);
  for (std::uint32_t k = 0; k < 3; ++k) {
    CAPTURE(k);
    CHECK(r.passes[k].stop == StopReason::variance_small);
    CHECK(r.passes[k].updates == 1);
    CHECK(r.passes[k].variance_ft2 < 1.0);
  }
  CHECK(r.updates == 3);
}

TEST_CASE("stopping: a slow decrease of S^2 (below delta_2) stops the iteration") {
  const auto model = scattered(40, 4);
  const Transform2 truth{1.0, 2.0, deg(10.0)};
  const PointIndex data = index_of(transformed(model, truth));
  RecognitionParams p;
  p.variance_small_squares2 = 0.0;
  p.variance_change_squares2 = 0.0;
  const Transform2 initial{1.5, 1.6, deg(13.0)};
  // Measure how much the first update lowers S^2, then set delta_2 just above / below it.
  Transform2 next;
  MatchSums before;
  REQUIRE(least_squares_step(model, data, initial, 3.0, next, before));
  const double drop = before.variance_ft2() - match_model(model, data, next, 3.0).variance_ft2();
  REQUIRE(drop > 0.0);
  p.variance_change_squares2 = drop * 1.01;
  Refinement r = refine_alignment(model, total_weight(model), data, initial, p);
  CHECK(r.passes[0].stop == StopReason::variance_change_small);
  CHECK(r.passes[0].updates == 1);
  p.variance_change_squares2 = drop * 0.99;
  r = refine_alignment(model, total_weight(model), data, initial, p);
  CHECK(r.passes[0].updates > 1);
  // delta_2 is in squared grid squares: at a 2 ft grid the same change is 4x as many ft^2.
  p.variance_change_squares2 = drop * 1.01 / 4.0;
  p.grid_size_ft = 2.0;
  p.search_radii_squares = {1.5, 1.0, 0.5};
  r = refine_alignment(model, total_weight(model), data, initial, p);
  CHECK(r.passes[0].radius_ft == 3.0);
  CHECK(r.passes[0].stop == StopReason::variance_change_small);
}

TEST_CASE("stopping: when S^2 rises the update is undone and the radius ends") {
  // M3 is 3.3 ft from D3 at the initial alignment (unmatched at r = 3); the update aligns M1
  // and M2 exactly, which brings M3 within 2.9 ft of D3: S^2 jumps from 0.04 to 4.2.
  const auto model = plane_points({{0.0, 0.0}, {10.0, 0.0}, {20.0, 0.0}});
  const auto data = index_of(plane_points({{0.0, 0.0}, {10.0, 0.0}, {20.0, 2.9}}));
  RecognitionParams p;
  p.variance_small_squares2 = 1.0;  // the thesis' delta_1: at r = 2 it stops after one update
  const Transform2 initial{0.0, 0.0, -0.02};
  const Refinement r = refine_alignment(model, 3.0, data, initial, p);
  REQUIRE(r.pass_count == 3);
  CHECK(r.passes[0].stop == StopReason::variance_rose);
  CHECK(r.passes[0].updates == 0);
  CHECK(r.passes[0].sums.matched == 2);
  // At r = 2 the far point stays unmatched: the update is taken and S^2 is ~0.
  CHECK(r.passes[1].stop == StopReason::variance_small);
  CHECK(r.passes[1].updates == 1);
  CHECK(r.model_to_data.theta_rad == Approx(0.0).margin(1e-6));
  CHECK(r.model_to_data.y_ft == Approx(0.0).margin(1e-6));
}

TEST_CASE("stopping: iteration limit and degenerate matches") {
  const auto model = scattered(30, 5);
  const Transform2 truth{0.5, 0.5, deg(5.0)};
  const PointIndex data = index_of(transformed(model, truth));
  RecognitionParams p;
  p.variance_small_squares2 = 0.0;
  p.variance_change_squares2 = 0.0;
  p.max_iterations_per_radius = 1;
  const Refinement r = refine_alignment(model, total_weight(model), data, {0.3, 0.3, deg(3.0)}, p);
  CHECK(r.passes[0].stop == StopReason::iteration_limit);
  CHECK(r.passes[0].updates == 1);
  // A single matched point cannot fix a rotation.
  const auto one = plane_points({{data.points()[0].x_ft, data.points()[0].y_ft}});
  const Refinement d = refine_alignment(one, 1.0, data, {0.0, 0.0, 0.0}, RecognitionParams{});
  CHECK(d.passes[0].stop == StopReason::degenerate);
  CHECK(std::isinf(MatchSums{1.0, 1, 0.0}.variance_ft2()));
}

TEST_CASE("early rejection: under half the weighted model matched at the largest radius") {
  // Ten model points; the data holds the images of the first k of them only.
  std::vector<std::pair<double, double>> xy;
  for (int i = 0; i < 10; ++i) xy.push_back({i * 7.0, (i % 3) * 5.0});
  const RecognitionParams p;
  for (int k : {4, 5}) {
    CAPTURE(k);
    const auto model = plane_points(xy);
    const auto data = index_of(plane_points({xy.begin(), xy.begin() + k}));
    const Refinement r = refine_alignment(model, 10.0, data, {}, p);
    CHECK(r.rejected_early == (k < 5));  // "at least half" is kept
    CHECK(r.initial_matched_weight == Approx(k));
  }
  // The check weighs: four points holding 60 % of the weight pass.
  std::vector<double> w(10, 0.4);
  for (int i = 0; i < 4; ++i) w[static_cast<std::size_t>(i)] = 1.5;
  const auto weighted = plane_points(xy, w);
  const auto data = index_of(plane_points({xy.begin(), xy.begin() + 4}));
  const Refinement r = refine_alignment(weighted, total_weight(weighted), data, {}, p);
  CHECK_FALSE(r.rejected_early);
}

TEST_CASE("radius schedule: (3, 2, 1) grid squares at grids of 0.5, 1, 2 and 3 ft") {
  const auto model = scattered(30, 6);
  for (double g : {0.5, 1.0, 2.0, 3.0}) {
    CAPTURE(g);
    RecognitionParams p;
    p.grid_size_ft = g;
    CHECK(search_radius_ft(p, 0) == 3.0 * g);
    CHECK(search_radius_ft(p, 1) == 2.0 * g);
    CHECK(search_radius_ft(p, 2) == 1.0 * g);
    CHECK(recognition_radius_ft(p) == 1.0 * g);
    // The same problem scaled by g refines through the scaled radii to the scaled answer.
    std::vector<PlanePoint> scaled = model;
    for (PlanePoint& m : scaled) {
      m.x_ft *= g;
      m.y_ft *= g;
    }
    const Transform2 truth{1.0 * g, -0.5 * g, deg(8.0)};
    const PointIndex data = index_of(transformed(scaled, truth), 3.0 * g);
    const Refinement r =
        refine_alignment(scaled, total_weight(scaled), data, {0.7 * g, -0.2 * g, deg(5.0)}, p);
    REQUIRE(r.pass_count == 3);
    CHECK(r.passes[0].radius_ft == 3.0 * g);
    CHECK(r.passes[1].radius_ft == 2.0 * g);
    CHECK(r.passes[2].radius_ft == 1.0 * g);
    CHECK(r.model_to_data.x_ft == Approx(truth.x_ft).margin(0.01 * g));
    CHECK(r.model_to_data.theta_rad == Approx(truth.theta_rad).margin(deg(0.1)));
    // A model point 1.5 squares from every data point matches at 2 squares, not at 1.
    const auto lone = plane_points({{0.0, 0.0}});
    const PointIndex near = index_of(plane_points({{1.5 * g, 0.0}}), 3.0 * g);
    CHECK(match_model(lone, near, {}, search_radius_ft(p, 1)).matched == 1);
    CHECK(match_model(lone, near, {}, search_radius_ft(p, 2)).matched == 0);
  }
}

TEST_CASE("matched data: data points are looked up in the model index through the inverse") {
  const auto model_points = plane_points({{0.0, 0.0}, {5.0, 0.0}, {0.0, 5.0}});
  auto& ws = recognition_workspace();
  PointIndex model;
  REQUIRE(model.build(model_points, 3.0, ws.model_cells, ws.model_points).has_value());
  const Transform2 t{10.0, 0.0, deg(90.0)};  // model (5, 0) -> data (10, 5)
  const auto data = plane_points({{10.0, 0.0}, {10.2, 5.0}, {3.0, 3.0}, {5.0, 0.0}});
  CHECK(count_matched_data(data, model, t, 1.0) == 3);  // (10,0), (10.2,5), (5,0) <- (0,5)
  CHECK(count_matched_data(data, model, t, 0.1) == 2);
}
