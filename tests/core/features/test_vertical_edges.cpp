// Tests of vertical-edge selection (2.3.4) on synthetic matched contours.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "marvel/core/features/vertical_edges.hpp"
#include "synthetic.hpp"
#include "thesis_rig.hpp"

using namespace marvel::core;
using namespace marvel::core::features;
using marvel::test::append_edge;
using marvel::test::mm;
using marvel::test::thesis_rig;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Scratch {
  std::array<Eigen::Vector3d, 1024> points{};
  std::array<Segment, 64> segments{};
  std::array<double, 3 * 1024> values{};
  std::array<EdgeFragment, 64> fragments{};
  VerticalEdgeScratch view() { return {points, segments, values, fragments}; }
};

struct Run {
  VerticalEdgeStats stats;
  std::vector<VerticalEdge> edges;
};

Run run(const std::vector<MatchedEdgel>& edgels, const VerticalEdgeParams& params = {},
        std::size_t capacity = 64) {
  static Scratch scratch;
  std::vector<VerticalEdge> storage(capacity);
  Bounded<VerticalEdge> out(storage);
  const auto stats = extract_vertical_edges(edgels, thesis_rig(), params, scratch.view(), out);
  REQUIRE(stats.has_value());
  return {*stats, std::vector<VerticalEdge>(out.begin(), out.end())};
}

// An edge of `length_ft` through (x_mm, y_mm) starting at z0, tilted `tilt_deg` in the x-z plane.
void edge(std::vector<MatchedEdgel>& e, std::uint32_t contour, double x_mm, double y_mm,
          double z0_mm, double length_ft, double tilt_deg = 0.0,
          marvel::test::EdgelNoise noise = {}) {
  const double len = mm(length_ft);
  const double t = tilt_deg * kPi / 180.0;
  append_edge(thesis_rig(), {x_mm, y_mm, z0_mm},
              {x_mm + len * std::sin(t), y_mm, z0_mm + len * std::cos(t)}, contour, e, noise);
}

}  // namespace

TEST_CASE("a vertical pole seen from 10 ft is kept with its 3-D end points") {
  std::vector<MatchedEdgel> e;
  edge(e, 7, 300.0, mm(10.0), 100.0, 5.0);
  const Run r = run(e);
  REQUIRE(r.edges.size() == 1);
  const VerticalEdge& v = r.edges[0];
  CHECK(v.contour == 7);
  CHECK(v.tilt_deg < 0.5);
  CHECK(v.support == e.size());
  CHECK(v.midpoint.x_mm == Approx(300.0).margin(1.0));
  CHECK(v.midpoint.y_mm == Approx(mm(10.0)).margin(1.0));
  // The ends lie within a row (about 3.6 mm at 10 ft) of the true ends.
  CHECK(v.bottom.z_mm == Approx(100.0).margin(5.0));
  CHECK(v.top.z_mm == Approx(100.0 + mm(5.0)).margin(5.0));
  CHECK(v.bottom.z_mm < v.top.z_mm);
  CHECK(v.uncertainty.min.y_mm < v.midpoint.y_mm);
  CHECK(v.uncertainty.max.y_mm > v.midpoint.y_mm);
  CHECK(r.stats.edges == 1);
}

TEST_CASE("a pole with disparities quantised to whole pixels is still found and bounded") {
  std::vector<MatchedEdgel> e;
  edge(e, 1, -400.0, mm(10.0), 0.0, 6.0, 0.0, {.disparity_step_px = 1.0});
  const Run r = run(e);
  REQUIRE(r.edges.size() == 1);
  const VerticalEdge& v = r.edges[0];
  CHECK(v.tilt_deg < 5.0);
  // The true midpoint is inside the discretisation bounds of the measured one.
  CHECK(v.uncertainty.min.y_mm <= mm(10.0));
  CHECK(v.uncertainty.max.y_mm >= mm(10.0));
}

TEST_CASE("tilt: 20 degrees from vertical is kept, 30 degrees is rejected") {
  std::vector<MatchedEdgel> e;
  edge(e, 1, 0.0, mm(10.0), 200.0, 4.0, 20.0);
  edge(e, 2, -900.0, mm(10.0), 200.0, 4.0, 30.0);
  const Run r = run(e);
  REQUIRE(r.edges.size() == 1);
  CHECK(r.edges[0].contour == 1);
  CHECK(r.edges[0].tilt_deg == Approx(20.0).margin(0.5));
  CHECK(r.stats.rejected_tilt == 1);
}

TEST_CASE("length: 2.5 ft is kept, 1.5 ft is rejected") {
  std::vector<MatchedEdgel> e;
  edge(e, 1, 0.0, mm(10.0), 200.0, 2.5);
  edge(e, 2, 600.0, mm(10.0), 200.0, 1.5);
  const Run r = run(e);
  REQUIRE(r.edges.size() == 1);
  CHECK(r.edges[0].contour == 1);
  CHECK(r.stats.rejected_short == 1);
}

TEST_CASE("reflections below the floor and ceiling features are rejected") {
  std::vector<MatchedEdgel> e;
  edge(e, 1, 0.0, mm(12.0), 0.0, 4.0);         // kept
  edge(e, 2, 500.0, mm(12.0), -mm(4.0), 4.0);  // reflection of a 4 ft edge in the floor
  edge(e, 3, -500.0, mm(20.0), mm(7.0), 2.5);  // 7 to 9.5 ft: at the ceiling
  const Run r = run(e);
  REQUIRE(r.edges.size() == 1);
  CHECK(r.edges[0].contour == 1);
  CHECK(r.stats.rejected_below_floor == 1);
  CHECK(r.stats.rejected_ceiling == 1);
  // A higher ceiling parameter keeps the high edge.
  VerticalEdgeParams high;
  high.ceiling_height_mm = mm(9.0);
  CHECK(run(e, high).edges.size() == 2);
}

TEST_CASE("an L-shaped contour keeps its vertical leg only") {
  std::vector<MatchedEdgel> e;
  marvel::test::append_corner(thesis_rig(), {-1200.0, mm(10.0), 300.0}, {0.0, mm(10.0), 300.0},
                              {0.0, mm(10.0), 300.0 + mm(4.0)}, 4, e);
  const Run r = run(e);
  REQUIRE(r.edges.size() == 1);
  CHECK(r.edges[0].bottom.z_mm == Approx(300.0).margin(10.0));
  CHECK(r.edges[0].midpoint.x_mm == Approx(0.0).margin(5.0));
  CHECK(r.stats.segments == 2);
  CHECK(r.stats.rejected_tilt == 1);
}

TEST_CASE("non-finite and non-positive disparities are ignored and counted") {
  std::vector<MatchedEdgel> e;
  edge(e, 1, 0.0, mm(10.0), 200.0, 4.0);
  e[5].disparity_px = std::numeric_limits<float>::quiet_NaN();
  e[9].x_left_px = std::numeric_limits<float>::infinity();
  e[12].disparity_px = -2.0f;
  e[20].disparity_px = 0.0f;
  const Run r = run(e);
  REQUIRE(r.edges.size() == 1);
  CHECK(r.stats.edgels_invalid == 4);
  CHECK(r.edges[0].support == e.size() - 4);
  // A contour of nothing but NaNs gives nothing and no error.
  std::vector<MatchedEdgel> all_bad(30);
  for (auto& m : all_bad) m.disparity_px = std::numeric_limits<float>::quiet_NaN();
  const Run r2 = run(all_bad);
  CHECK(r2.edges.empty());
  CHECK(r2.stats.edgels_invalid == 30);
}

TEST_CASE("more edges than capacity are counted, not written past the end") {
  std::vector<MatchedEdgel> e;
  for (std::uint32_t i = 0; i < 20; ++i) edge(e, i, -1500.0 + 150.0 * i, mm(10.0), 0.0, 3.0);
  std::vector<VerticalEdge> storage(6);
  Bounded<VerticalEdge> out(std::span<VerticalEdge>(storage).first(5));
  static Scratch scratch;
  const auto stats = extract_vertical_edges(e, thesis_rig(), {}, scratch.view(), out);
  REQUIRE(stats.has_value());
  CHECK(stats->edges == 20);
  CHECK(out.size() == 5);
  CHECK(out.dropped() == 15);
  CHECK(storage[5].support == 0);  // untouched
}

TEST_CASE("a contour longer than the scratch is cut and the cut is counted") {
  std::vector<MatchedEdgel> e;
  edge(e, 1, 0.0, mm(10.0), mm(1.0), 6.0);  // 190 rows; the first 100 span 3 ft
  REQUIRE(e.size() > 150);
  std::array<Eigen::Vector3d, 100> points{};
  std::array<Segment, 8> segments{};
  std::array<double, 300> values{};
  std::vector<VerticalEdge> storage(4);
  Bounded<VerticalEdge> out(storage);
  const auto stats = extract_vertical_edges(e, thesis_rig(), {},
                                            VerticalEdgeScratch{points, segments, values, {}}, out);
  REQUIRE(stats.has_value());
  CHECK(stats->edgels_dropped == e.size() - 100);
  REQUIRE(out.size() == 1);
  CHECK(out[0].support == 100);
  CHECK(out[0].length_mm == Approx(99.0 / 190.0 * mm(6.0)).epsilon(0.03));
}

TEST_CASE("bad parameters and an unusable rig are errors") {
  std::vector<MatchedEdgel> e;
  edge(e, 1, 0.0, mm(10.0), 0.0, 3.0);
  static Scratch scratch;
  std::vector<VerticalEdge> storage(4);
  Bounded<VerticalEdge> out(storage);
  VerticalEdgeParams p;
  p.max_tilt_deg = std::numeric_limits<double>::quiet_NaN();
  CHECK(extract_vertical_edges(e, thesis_rig(), p, scratch.view(), out).error() ==
        Error::invalid_argument);
  StereoRig rig = thesis_rig();
  rig.baseline_mm = -1.0;
  CHECK(extract_vertical_edges(e, rig, {}, scratch.view(), out).error() == Error::invalid_argument);
  CHECK(extract_vertical_edges(e, thesis_rig(), {}, VerticalEdgeScratch{}, out).error() ==
        Error::invalid_argument);
}

TEST_CASE("the edge's sign is the contour's first non-horizontal sign") {
  std::vector<MatchedEdgel> e;
  edge(e, 1, 0.0, mm(10.0), 200.0, 4.0);
  for (auto& m : e) m.sign = EdgeSign::negative;
  for (int i = 0; i < 3; ++i) {
    e[static_cast<std::size_t>(i)].sign = EdgeSign::horizontal;
    e[static_cast<std::size_t>(i)].interpolated = true;
  }
  const Run r = run(e);
  REQUIRE(r.edges.size() == 1);
  CHECK(r.edges[0].sign == EdgeSign::negative);
}

namespace {

// Left-image contour points of the image segment (x0, y0)-(x1, y1), one per row, as one contour.
void contour_line(double x0, int y0, double x1, int y1, EdgeSign sign,
                  std::vector<EdgePoint>& points, std::vector<stereo::EdgeContour>& contours) {
  stereo::EdgeContour c;
  c.first = static_cast<std::uint32_t>(points.size());
  for (int y = y0; y <= y1; ++y) {
    EdgePoint p;
    p.x_px = static_cast<float>(x0 + (x1 - x0) * (y - y0) / (y1 - y0));
    p.y_px = static_cast<std::int16_t>(y);
    p.sign = sign;
    p.contour = static_cast<std::uint32_t>(contours.size());
    points.push_back(p);
  }
  c.count = static_cast<std::uint32_t>(points.size()) - c.first;
  contours.push_back(c);
}

}  // namespace

TEST_CASE("left-image vertical edges: long near-vertical pieces with their horizon column") {
  const StereoRig rig = thesis_rig();
  std::vector<EdgePoint> points;
  std::vector<stereo::EdgeContour> contours;
  contour_line(100.0, 20, 100.0, 150, EdgeSign::positive, points, contours);   // vertical
  contour_line(200.0, 150, 210.0, 210, EdgeSign::negative, points, contours);  // leans 9.5 deg
  contour_line(50.0, 30, 90.0, 80, EdgeSign::positive, points, contours);      // leans 38 deg
  contour_line(250.0, 40, 250.0, 50, EdgeSign::positive, points, contours);    // 10 rows
  static Scratch scratch;
  std::vector<ImageEdge> storage(8);
  Bounded<ImageEdge> out(storage);
  std::vector<float> disparities(points.size(), 12.5f);
  for (std::size_t i = 0; i < 40; ++i) disparities[i] = -1.0e30f;  // part unmatched
  const auto stats =
      extract_image_edges(points, contours, disparities, rig, {}, scratch.view(), out);
  REQUIRE(stats.has_value());
  CHECK(stats->contours == 4);
  CHECK(stats->rejected_tilt == 1);
  CHECK(stats->rejected_short == 1);
  REQUIRE(out.size() == 2);
  CHECK(out[0].column_px == Approx(100.0).margin(1e-3));
  CHECK(out[0].length_px == Approx(130.0).margin(0.5));
  CHECK(out[0].sign == EdgeSign::positive);
  CHECK(out[0].disparity_px == Approx(12.5));
  // The leaning piece's line, extended to the horizon row cy: x = 200 + (cy - 150) / 6.
  CHECK(out[1].column_px == Approx(200.0 + (rig.left_centre.y_px - 150.0) / 6.0).margin(1e-3));
  CHECK(out[1].sign == EdgeSign::negative);
  CHECK(stats->with_disparity == 2);
  // Without disparities; with a disparity list of the wrong size.
  out.clear();
  const auto plain = extract_image_edges(points, contours, {}, rig, {}, scratch.view(), out);
  REQUIRE(plain.has_value());
  CHECK(plain->with_disparity == 0);
  CHECK(out[0].disparity_px == 0.0);
  const std::vector<float> short_list(3, 1.0f);
  CHECK(extract_image_edges(points, contours, short_list, rig, {}, scratch.view(), out).error() ==
        Error::invalid_argument);
  // A contour pointing past the points is counted, not read.
  std::vector<stereo::EdgeContour> bad = contours;
  bad.push_back({static_cast<std::uint32_t>(points.size()) - 2, 10, 0});
  out.clear();
  const auto counted = extract_image_edges(points, bad, {}, rig, {}, scratch.view(), out);
  REQUIRE(counted.has_value());
  CHECK(counted->points_invalid == 10);
  CHECK(out.size() == 2);
}

TEST_CASE("collinear pieces of different contours are grouped into one edge") {
  // A 3.6 ft vertical at 10 ft cut into three contours of 1.2 ft by 1.5 in gaps (shelves), as
  // the edge stage links a bookcase side; each piece alone is shorter than 2 ft.
  std::vector<MatchedEdgel> e;
  const double gap = mm(1.5 / 12.0);
  for (std::uint32_t k = 0; k < 3; ++k) {
    const double z0 = mm(1.0) + k * (mm(1.2) + gap);
    append_edge(thesis_rig(), {300.0, mm(10.0), z0}, {300.0, mm(10.0), z0 + mm(1.2)}, 10 + k, e);
  }
  const Run r = run(e);
  REQUIRE(r.edges.size() == 1);
  CHECK(r.stats.grouped == 2);
  CHECK(r.edges[0].bottom.z_mm == Approx(mm(1.0)).margin(15.0));
  CHECK(r.edges[0].top.z_mm == Approx(mm(1.0) + 3.0 * mm(1.2) + 2.0 * gap).margin(15.0));
  CHECK(r.edges[0].midpoint.y_mm == Approx(mm(10.0)).epsilon(0.005));
  CHECK(r.edges[0].contour == 10);
  // Without grouping: three short pieces.
  VerticalEdgeParams alone;
  alone.group_collinear = false;
  const Run r2 = run(e, alone);
  CHECK(r2.edges.empty());
  CHECK(r2.stats.rejected_short == 3);
}

TEST_CASE("pieces that are not collinear, of opposite sign or far apart are not grouped") {
  std::vector<MatchedEdgel> e;
  const auto piece = [&](double x_mm, double y_ft, double z0_ft, std::uint32_t contour,
                         EdgeSign sign) {
    append_edge(thesis_rig(), {x_mm, mm(y_ft), mm(z0_ft)}, {x_mm, mm(y_ft), mm(z0_ft + 1.2)},
                contour, e, {}, sign);
  };
  piece(300.0, 10.0, 1.0, 1, EdgeSign::positive);
  piece(300.0 + 45.0, 10.0, 2.25, 2, EdgeSign::positive);  // 4.5 px to the side
  piece(-600.0, 10.0, 1.0, 3, EdgeSign::positive);
  piece(-600.0, 10.0, 2.25, 4, EdgeSign::negative);  // opposite sign
  piece(900.0, 10.0, 1.0, 5, EdgeSign::positive);
  piece(900.0, 10.0, 3.7, 6, EdgeSign::positive);  // 1.5 ft gap: 48 rows
  piece(1500.0, 10.0, 1.0, 7, EdgeSign::positive);
  piece(1500.0, 12.0, 2.25, 8, EdgeSign::positive);  // other depth
  const Run r = run(e);
  CHECK(r.stats.grouped == 0);
  CHECK(r.edges.empty());
}

TEST_CASE("left-image vertical edges: collinear pieces of several contours form one edge") {
  const StereoRig rig = thesis_rig();
  std::vector<EdgePoint> points;
  std::vector<stereo::EdgeContour> contours;
  // One vertical line at column 120 cut into three 12-row contours by 3-row gaps (junctions),
  // and a lone 12-row piece elsewhere.
  for (int k = 0; k < 3; ++k) {
    contour_line(120.0, 40 + 15 * k, 120.0, 51 + 15 * k, EdgeSign::negative, points, contours);
  }
  contour_line(30.0, 40, 30.0, 51, EdgeSign::negative, points, contours);
  static Scratch scratch;
  std::vector<ImageEdge> storage(8);
  Bounded<ImageEdge> out(storage);
  const auto stats = extract_image_edges(points, contours, {}, rig, {}, scratch.view(), out);
  REQUIRE(stats.has_value());
  CHECK(stats->grouped == 2);
  REQUIRE(out.size() == 1);
  CHECK(out[0].column_px == Approx(120.0).margin(1e-3));
  CHECK(out[0].length_px == Approx(41.0).margin(0.5));
  CHECK(out[0].sign == EdgeSign::negative);
  ImageEdgeParams alone;
  alone.group_collinear = false;
  out.clear();
  const auto plain = extract_image_edges(points, contours, {}, rig, alone, scratch.view(), out);
  REQUIRE(plain.has_value());
  CHECK(out.empty());
  CHECK(plain->rejected_short == 4);
}

TEST_CASE("a piece after a turn of its contour takes its own sign (sign_per_piece, default)") {
  // One contour runs up the left side of a bar (positive), jumps across and runs down the right
  // side (negative), as a zero-crossing contour turns along a cross bar; a second contour
  // continues the right side above a 1.5 in gap. Each piece alone is 1.2 ft, under 2 ft.
  std::vector<MatchedEdgel> e;
  const double z0 = mm(1.0);
  const double gap = mm(1.5 / 12.0);
  append_edge(thesis_rig(), {300.0, mm(10.0), z0}, {300.0, mm(10.0), z0 + mm(1.2)}, 1, e, {},
              EdgeSign::positive);
  append_edge(thesis_rig(), {600.0, mm(10.0), z0 + mm(1.2)}, {600.0, mm(10.0), z0}, 1, e, {},
              EdgeSign::negative);
  append_edge(thesis_rig(), {600.0, mm(10.0), z0 + mm(1.2) + gap},
              {600.0, mm(10.0), z0 + mm(2.4) + gap}, 2, e, {}, EdgeSign::negative);

  // The contour's first sign (sign_per_piece off): the right side's lower piece is taken as
  // positive and cannot join the negative piece above it.
  VerticalEdgeParams contour_sign;
  contour_sign.sign_per_piece = false;
  const Run first = run(e, contour_sign);
  CHECK(first.edges.empty());
  CHECK(first.stats.grouped == 0);

  // The default: each piece's own sign.
  CHECK(VerticalEdgeParams{}.sign_per_piece);
  const VerticalEdgeParams per_piece;
  const Run own = run(e, per_piece);
  REQUIRE(own.edges.size() == 1);
  CHECK(own.stats.grouped == 1);
  CHECK(own.edges[0].sign == EdgeSign::negative);
  CHECK(own.edges[0].midpoint.x_mm == Approx(600.0).margin(20.0));
  CHECK(own.edges[0].bottom.z_mm == Approx(z0).margin(15.0));
  CHECK(own.edges[0].top.z_mm == Approx(z0 + mm(2.4) + gap).margin(15.0));

  // A contour of one sign gives the same edges either way.
  std::vector<MatchedEdgel> plain;
  edge(plain, 3, 0.0, mm(10.0), 200.0, 4.0);
  const Run a = run(plain, contour_sign);
  const Run b = run(plain, per_piece);
  REQUIRE(a.edges.size() == 1);
  REQUIRE(b.edges.size() == 1);
  CHECK(a.edges[0].sign == b.edges[0].sign);
  CHECK(a.edges[0].length_mm == b.edges[0].length_mm);
}

TEST_CASE("grouping from per-sign lists makes the plain pair scan's absorptions, in order") {
  // Random stacks of short near-vertical pieces of three signs, many of them collinear within
  // the tolerances and many near misses, in random order.
  std::mt19937 rng(4242u);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uint32_t total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<EdgeFragment> f;
    const int n = 2 + static_cast<int>(unit(rng) * 300.0);
    for (int k = 0; k < n; ++k) {
      EdgeFragment x;
      const double column = std::floor(unit(rng) * 8.0) * 30.0 + unit(rng) * 4.0;
      const double low = unit(rng) * 200.0 - 100.0;
      const double len = 5.0 + unit(rng) * 40.0;
      const double lean = (unit(rng) - 0.5) * 0.1;
      const double disparity = 5.0 + std::floor(unit(rng) * 3.0) * 2.0 + unit(rng);
      x.low = Eigen::Vector3d(column, low, disparity);
      x.high = Eigen::Vector3d(column + lean * len, low + len, disparity + unit(rng) * 0.5);
      x.support = 4 + static_cast<std::uint32_t>(len);
      x.contour = static_cast<std::uint32_t>(k);
      x.covered_px = len;
      x.disparity_px = disparity;
      x.disparity_support = unit(rng) < 0.3 ? 0.0 : static_cast<double>(x.support);
      const double s = unit(rng);
      x.sign =
          s < 0.45 ? EdgeSign::positive : (s < 0.9 ? EdgeSign::negative : EdgeSign::horizontal);
      x.alive = unit(rng) > 0.05;
      f.push_back(x);
    }
    std::vector<EdgeFragment> g = f;
    const std::uint32_t plain =
        features::detail::group_collinear_fragments(f, 40.0, 3.0, 2.5, 2.0, true);
    const std::uint32_t listed =
        features::detail::group_collinear_fragments(g, 40.0, 3.0, 2.5, 2.0, false);
    REQUIRE(plain == listed);
    total += plain;
    for (std::size_t k = 0; k < f.size(); ++k) {
      CHECK(f[k].alive == g[k].alive);
      CHECK(f[k].low == g[k].low);
      CHECK(f[k].high == g[k].high);
      CHECK(f[k].support == g[k].support);
      CHECK(f[k].covered_px == g[k].covered_px);
      CHECK(f[k].disparity_px == g[k].disparity_px);
      CHECK(f[k].disparity_support == g[k].disparity_support);
    }
  }
  CHECK(total > 1000u);
}
