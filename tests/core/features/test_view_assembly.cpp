// Tests of 360-degree assembly (2.3.5): rotation, interval matching, an 8-view allocation check.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "alloc_guard_catch.hpp"
#include "marvel/core/features/view_assembly.hpp"
#include "marvel/core/features/workspace.hpp"
#include "synthetic.hpp"
#include "thesis_rig.hpp"

using namespace marvel::core;
using namespace marvel::core::features;
using marvel::test::mm;
using marvel::test::thesis_rig;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

struct Pole {
  double x_mm, y_mm;  // floor position, first view's frame
  EdgeSign sign;
};

// Matched edgels of every pole visible from a view with heading `heading_deg`, clipped to the
// image (rows and columns), one contour per pole.
std::vector<MatchedEdgel> view_edgels(const StereoRig& rig, const std::vector<Pole>& poles,
                                      double heading_deg) {
  std::vector<MatchedEdgel> out;
  std::uint32_t contour = 0;
  for (const Pole& p : poles) {
    const RobotPoint base = rotate_about_z({p.x_mm, p.y_mm, 0.0}, -heading_deg);
    if (base.y_mm < 300.0) continue;
    std::vector<MatchedEdgel> e;
    marvel::test::append_edge(rig, base, {base.x_mm, base.y_mm, mm(8.0)}, contour, e, {}, p.sign);
    for (const MatchedEdgel& m : e) {
      if (m.y_px >= 0 && m.y_px < rig.image.height && m.x_left_px >= 0.0f &&
          m.x_left_px < static_cast<float>(rig.image.width)) {
        out.push_back(m);
      }
    }
    ++contour;
  }
  return out;
}

std::vector<Pole> random_room(std::uint32_t seed, int n, double min_ft, double max_ft) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> az(-180.0, 180.0);
  std::uniform_real_distribution<double> range(min_ft, max_ft);
  std::vector<Pole> poles;
  for (int i = 0; i < n; ++i) {
    const double a = az(rng) * kDeg;
    const double r = mm(range(rng));
    poles.push_back({-r * std::sin(a), r * std::cos(a),
                     (rng() & 1u) != 0 ? EdgeSign::positive : EdgeSign::negative});
  }
  return poles;
}

// Image edges of a set of feature azimuths (degrees CCW from the first view) seen with heading
// theta: bearing = theta - azimuth, column = cx + f/w tan(bearing); only the visible ones.
struct Feature {
  double azimuth_deg;
  EdgeSign sign;
};

std::vector<ImageEdge> image_of(const StereoRig& rig, const std::vector<Feature>& features,
                                double heading_deg) {
  std::vector<ImageEdge> out;
  for (const Feature& f : features) {
    const double bearing = heading_deg - f.azimuth_deg;
    if (std::abs(bearing) > 27.0) continue;
    const double col =
        rig.left_centre.x_px + rig.focal_length_mm / rig.pixel_width_mm * std::tan(bearing * kDeg);
    if (col >= 0.0 && col < rig.image.width) out.push_back({col, f.sign});
  }
  return out;
}

// The 3-D vertical edges' midpoint columns as image edges (what a view's 2-D edges would give
// for these synthetic poles).
void image_edges_of(std::span<const VerticalEdge> edges, Bounded<ImageEdge>& out) {
  for (const VerticalEdge& e : edges) out.push(ImageEdge{e.left_column_px, e.sign});
}

struct MatchScratch {
  std::array<SignedBearing, 256> previous{};
  std::array<SignedBearing, 256> current{};
  std::array<IntervalCandidate, 4096> candidates{};
  IntervalMatchScratch view() { return {previous, current, candidates}; }
};

}  // namespace

TEST_CASE("rotate_about_z: counter-clockwise, a quarter turn maps forward to left") {
  const RobotPoint p = rotate_about_z({0.0, 1000.0, 5.0}, 90.0);
  CHECK(p.x_mm == Approx(-1000.0));
  CHECK(p.y_mm == Approx(0.0).margin(1e-9));
  CHECK(p.z_mm == 5.0);
  const RobotPoint q = rotate_about_z(rotate_about_z({123.0, 456.0, 7.0}, 33.0), -33.0);
  CHECK(q.x_mm == Approx(123.0));
  CHECK(q.y_mm == Approx(456.0));
}

TEST_CASE("a pole seen in views at 0, 45 and 90 degrees lands at the same room point") {
  // A wide-angle variant of the rig (3 mm lenses, about 100 degrees field of view) so that one
  // pole is in all three views.
  StereoRig rig = thesis_rig();
  rig.focal_length_mm = 3.0;
  const RobotPoint room{-mm(4.0), mm(6.0), 0.0};  // 33.7 deg left of the first view's forward
  static std::array<Eigen::Vector3d, 1024> points{};
  static std::array<Segment, 64> segments{};
  static std::array<double, 3 * 1024> values{};
  std::vector<VerticalEdge> data(8);
  Bounded<VerticalEdge> data_set(data);
  for (double heading : {0.0, 45.0, 90.0}) {
    CAPTURE(heading);
    const RobotPoint seen = rotate_about_z(room, -heading);
    REQUIRE(seen.y_mm > 0.0);
    std::vector<MatchedEdgel> e;
    marvel::test::append_edge(rig, {seen.x_mm, seen.y_mm, mm(1.0)}, {seen.x_mm, seen.y_mm, mm(6.0)},
                              1, e);
    std::array<VerticalEdge, 2> view_storage{};
    Bounded<VerticalEdge> view(view_storage);
    REQUIRE(extract_vertical_edges(e, rig, {}, {points, segments, values, {}}, view).has_value());
    REQUIRE(view.size() == 1);
    // In its own view the pole is not at the room point (except at heading 0).
    if (heading != 0.0) CHECK(std::abs(view[0].midpoint.x_mm - room.x_mm) > 500.0);
    REQUIRE(add_view_to_data_set(view.items(), heading, static_cast<std::uint16_t>(heading / 45),
                                 data_set)
                .value() == 1);
  }
  REQUIRE(data_set.size() == 3);
  for (const VerticalEdge& v : data_set) {
    CAPTURE(v.view);
    CHECK(v.midpoint.x_mm == Approx(room.x_mm).margin(2.0));
    CHECK(v.midpoint.y_mm == Approx(room.y_mm).margin(2.0));
    CHECK(v.bottom.x_mm == Approx(room.x_mm).margin(2.0));
    CHECK(v.top.y_mm == Approx(room.y_mm).margin(2.0));
    // The rotated bounds still contain the point.
    CHECK(v.uncertainty.min.x_mm <= v.midpoint.x_mm);
    CHECK(v.uncertainty.max.x_mm >= v.midpoint.x_mm);
    CHECK(v.uncertainty.min.y_mm <= v.midpoint.y_mm);
    CHECK(v.uncertainty.max.y_mm >= v.midpoint.y_mm);
  }
  CHECK(data_set[2].view == 2);
  CHECK(
      add_view_to_data_set(data_set.items(), std::numeric_limits<double>::quiet_NaN(), 0, data_set)
          .error() == Error::invalid_argument);
}

namespace {

// One interval-matching trial: a room of 240 features at random azimuths; the previous view at
// heading 0, the current one at `true_rotation`; each image loses `missing` of its features and
// gains `extra` random ones; columns get Gaussian noise of `noise_px`.
struct Trial {
  bool found = false;
  double error_deg = std::numeric_limits<double>::infinity();
  int common = 0;  // features left in both images
  ViewRotation rotation;
};

Trial trial(std::uint32_t seed, double true_rotation, double odometry, double missing, double extra,
            double noise_px) {
  const StereoRig rig = thesis_rig();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> az(-180.0, 180.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px > 0.0 ? noise_px : 1.0);
  std::vector<Feature> room;
  for (int i = 0; i < 240; ++i) {
    room.push_back({az(rng), (rng() & 1u) != 0 ? EdgeSign::positive : EdgeSign::negative});
  }
  std::vector<std::uint8_t> in_previous(room.size(), 0);
  std::vector<std::uint8_t> in_current(room.size(), 0);
  const auto degrade = [&](double heading, std::vector<std::uint8_t>& seen) {
    std::vector<ImageEdge> kept;
    std::size_t visible = 0;
    for (std::size_t i = 0; i < room.size(); ++i) {
      const auto one = image_of(rig, {room[i]}, heading);
      if (one.empty()) continue;
      ++visible;
      if (unit(rng) < missing) continue;
      kept.push_back(one[0]);
      seen[i] = 1;
    }
    const auto n_extra =
        static_cast<std::size_t>(std::lround(extra * static_cast<double>(visible)));
    for (std::size_t i = 0; i < n_extra; ++i) {
      kept.push_back({unit(rng) * rig.image.width,
                      (rng() & 1u) != 0 ? EdgeSign::positive : EdgeSign::negative});
    }
    if (noise_px > 0.0) {
      for (ImageEdge& e : kept) e.column_px += noise(rng);
    }
    return kept;
  };
  const auto previous = degrade(0.0, in_previous);
  const auto current = degrade(true_rotation, in_current);
  Trial t;
  for (std::size_t i = 0; i < room.size(); ++i) t.common += in_previous[i] & in_current[i];
  static MatchScratch scratch;
  const auto r = measure_view_rotation(previous, current, rig, odometry, {}, scratch.view());
  t.found = r.has_value();
  if (r) {
    t.rotation = *r;
    t.error_deg = std::abs(r->rotation_deg - true_rotation);
  }
  return t;
}

}  // namespace

TEST_CASE("interval matching recovers a known rotation without noise") {
  const Trial t = trial(1, 21.37, 20.0, 0.0, 0.0, 0.0);
  REQUIRE(t.found);
  CHECK(t.error_deg < 1e-6);
  CHECK(t.rotation.matched_edges == static_cast<std::uint32_t>(t.common));
  CHECK(t.rotation.confidence > 0.8);
  CHECK(t.rotation.residual_rms_deg < 1e-6);
  for (std::uint32_t seed = 2; seed < 40; ++seed) {
    CAPTURE(seed);
    const double truth = 20.0 + 6.0 * (seed % 7) / 7.0 - 3.0;  // slip of -3..+2.1 deg
    const Trial s = trial(seed, truth, 20.0, 0.0, 0.0, 0.0);
    CHECK(s.found);
    CHECK(s.error_deg < 0.1);
  }
}

// Over many random rooms: whenever at least `min_common` features survive in both images the
// rotation must be found within `limit_deg`; with fewer it may be refused but never wrong.
void robustness(std::uint32_t first_seed, int trials, double missing, double extra, double noise_px,
                double limit_deg, int& found, double& worst_deg) {
  found = 0;
  worst_deg = 0.0;
  for (std::uint32_t seed = first_seed; seed < first_seed + static_cast<std::uint32_t>(trials);
       ++seed) {
    const double truth = 20.0 + 0.1 * (seed % 40) - 2.0;
    const Trial t = trial(seed, truth, 20.0, missing, extra, noise_px);
    CAPTURE(seed, t.common, t.found, t.error_deg, t.rotation.matched_edges);
    if (t.common >= 4) CHECK(t.found);
    if (t.found) {
      ++found;
      CHECK(t.error_deg <= limit_deg);
      if (t.error_deg > worst_deg) worst_deg = t.error_deg;
    }
  }
}

TEST_CASE("interval matching is robust to 30% missing and 30% extra edges") {
  int found = 0;
  double worst = 0.0;
  robustness(100, 60, 0.3, 0.3, 0.0, 0.1, found, worst);
  CHECK(found >= 55);
  // Exact columns, but an extra edge that happens to fit within the inlier band (at least half
  // an interval sigma, 0.125 deg) can join the estimate.
  CHECK(worst < 0.05);
}

TEST_CASE("interval matching with 0.5 px column noise is within 0.5 degrees") {
  int found = 0;
  double worst = 0.0;
  robustness(200, 60, 0.0, 0.0, 0.5, 0.5, found, worst);
  CHECK(found == 60);
  CHECK(worst < 0.25);
  // Noise and missing/extra edges together.
  robustness(300, 60, 0.3, 0.3, 0.5, 0.5, found, worst);
  CHECK(found >= 55);
}

TEST_CASE("interval matching reports not_found instead of guessing") {
  const StereoRig rig = thesis_rig();
  static MatchScratch scratch;
  const std::vector<ImageEdge> prev{{40, EdgeSign::positive},
                                    {90, EdgeSign::negative},
                                    {150, EdgeSign::positive},
                                    {200, EdgeSign::negative}};
  // Nothing in the current image.
  CHECK(measure_view_rotation(prev, {}, rig, 20.0, {}, scratch.view()).error() == Error::not_found);
  // The same edges with every sign flipped cannot match when signs are used.
  std::vector<ImageEdge> flipped = prev;
  for (ImageEdge& e : flipped) {
    e.sign = e.sign == EdgeSign::positive ? EdgeSign::negative : EdgeSign::positive;
  }
  CHECK(measure_view_rotation(prev, flipped, rig, 0.0, {}, scratch.view()).error() ==
        Error::not_found);
  IntervalMatchParams unsigned_match;
  unsigned_match.match_signs = false;
  const auto r = measure_view_rotation(prev, flipped, rig, 0.0, unsigned_match, scratch.view());
  REQUIRE(r.has_value());
  CHECK(r->rotation_deg == Approx(0.0).margin(1e-9));
  // NaN columns are ignored and counted; a NaN odometry is an argument error.
  std::vector<ImageEdge> with_nan = prev;
  with_nan.push_back({std::numeric_limits<double>::quiet_NaN(), EdgeSign::positive});
  const auto r2 = measure_view_rotation(with_nan, prev, rig, 0.0, {}, scratch.view());
  REQUIRE(r2.has_value());
  CHECK(r2->edges_invalid == 1);
  CHECK(r2->matched_edges == 4);
  CHECK(measure_view_rotation(prev, prev, rig, std::numeric_limits<double>::infinity(), {},
                              scratch.view())
            .error() == Error::invalid_argument);
}

TEST_CASE("interval matching counts edges and candidates beyond its scratch") {
  const StereoRig rig = thesis_rig();
  std::vector<ImageEdge> many;
  for (int i = 0; i < 40; ++i) many.push_back({7.0 * i + 0.3 * (i % 3), EdgeSign::positive});
  std::array<SignedBearing, 16> a{};
  std::array<SignedBearing, 16> b{};
  std::array<IntervalCandidate, 32> c{};
  const auto r = measure_view_rotation(many, many, rig, 0.0, {}, {a, b, c});
  REQUIRE(r.has_value());
  CHECK(r->edges_dropped == 48);
  CHECK(r->candidates + r->candidates_dropped > 32);
  CHECK(r->candidates == 32);
  CHECK(r->rotation_deg == Approx(0.0).margin(1e-9));
}

TEST_CASE("18 views at 20 degrees with wheel slip: measured rotations put poles in one place") {
  const StereoRig rig = thesis_rig();
  const std::vector<Pole> room = random_room(7, 70, 6.0, 25.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> slip(-3.0, 3.0);
  static FeaturesWorkspace<profiles::thesis_288x227> ws;
  ws.data_set_edges.reset();
  double true_heading = 0.0;
  double heading = 0.0;
  int measured = 0;
  for (std::uint16_t k = 0; k < 18; ++k) {
    if (k > 0) true_heading += 20.0 + slip(rng);
    const auto edgels = view_edgels(rig, room, true_heading);
    ws.view_edges.reset();
    REQUIRE(extract_vertical_edges(edgels, rig, {}, ws.vertical_edge_scratch(), ws.view_edges)
                .has_value());
    ws.current_image_edges.reset();
    image_edges_of(ws.view_edges.items(), ws.current_image_edges);
    if (k > 0) {
      const auto r =
          measure_view_rotation(ws.previous_image_edges.items(), ws.current_image_edges.items(),
                                rig, 20.0, {}, ws.interval_match_scratch());
      if (r) {
        ++measured;
        heading += r->rotation_deg;
      } else {
        heading += 20.0;  // odometry
      }
    }
    CAPTURE(k, true_heading, heading);
    REQUIRE(std::abs(heading - true_heading) < 0.05);
    REQUIRE(add_view_to_data_set(ws.view_edges.items(), heading, k, ws.data_set_edges));
    ws.previous_image_edges = ws.current_image_edges;
  }
  CHECK(measured == 17);
  // Every assembled edge is within 3 in of a pole of the room.
  for (const VerticalEdge& v : ws.data_set_edges) {
    double best = 1e18;
    for (const Pole& p : room)
      best = std::min(best, std::hypot(v.midpoint.x_mm - p.x_mm, v.midpoint.y_mm - p.y_mm));
    CHECK(best < 76.2);
  }
  CHECK(ws.data_set_edges.size() > room.size());  // poles seen in overlapping views
  CHECK(ws.data_set_edges.dropped() == 0);
}

TEST_CASE("a full 8-view assembly down to the data set allocates nothing") {
  const StereoRig rig = thesis_rig();
  const std::vector<Pole> room = random_room(3, 40, 5.0, 22.0);
  std::vector<std::vector<MatchedEdgel>> views;
  for (int k = 0; k < 8; ++k) views.push_back(view_edgels(rig, room, 45.0 * k));
  static FeaturesWorkspace<profiles::thesis_288x227> ws;
  std::array<bool, 8> ok{};
  std::array<double, 8> headings{};
  std::uint32_t extracted = 0;
  Result<FloorGridStats> grid = std::unexpected(Error::empty_input);

  MARVEL_REQUIRE_NO_ALLOCATIONS({
    ws.data_set_edges.reset();
    ws.previous_image_edges.reset();
    double heading = 0.0;
    for (std::size_t k = 0; k < views.size(); ++k) {
      ws.view_edges.reset();
      const auto stats = extract_vertical_edges(views[k], rig, VerticalEdgeParams{},
                                                ws.vertical_edge_scratch(), ws.view_edges);
      ok[k] = stats.has_value();
      if (stats) extracted += stats->edges;
      ws.current_image_edges.reset();
      image_edges_of(ws.view_edges.items(), ws.current_image_edges);
      if (k > 0) {
        // A turntable: 45 deg steps; the matcher refines them when the 10 deg overlap suffices.
        const auto r =
            measure_view_rotation(ws.previous_image_edges.items(), ws.current_image_edges.items(),
                                  rig, 45.0, IntervalMatchParams{}, ws.interval_match_scratch());
        heading += r ? r->rotation_deg : 45.0;
      }
      headings[k] = heading;
      ok[k] = ok[k] && add_view_to_data_set(ws.view_edges.items(), heading,
                                            static_cast<std::uint16_t>(k), ws.data_set_edges)
                           .has_value();
      ws.previous_image_edges = ws.current_image_edges;
    }
    FloorGridParams grid_params;
    grid_params.spread_uncertain_features = true;
    grid = build_floor_data_set(ws.data_set_edges.items(), grid_params, ws.grid_cells, ws.data_set);
  });

  for (std::size_t k = 0; k < 8; ++k) {
    CAPTURE(k);
    CHECK(ok[k]);
    CHECK(headings[k] == Approx(45.0 * static_cast<double>(k)).margin(0.05));
  }
  REQUIRE(grid.has_value());
  CHECK(extracted > 30);
  CHECK(grid->features == ws.data_set_edges.size());
  CHECK(ws.data_set.size() > 20);
  CHECK(ws.data_set.dropped() == 0);
  double total = 0.0;
  for (const DataPoint& d : ws.data_set) total += d.weight;
  CHECK(total > 20.0);
}

TEST_CASE("without enough agreeing edges the odometry is used and reported as such") {
  const StereoRig rig = thesis_rig();
  static MatchScratch scratch;
  const std::vector<ImageEdge> prev{{40, EdgeSign::positive}, {90, EdgeSign::negative}};
  const ViewRotation r = measure_view_rotation_or_odometry(prev, {}, rig, 19.5, {}, scratch.view());
  CHECK_FALSE(r.measured);
  CHECK(r.why == Error::not_found);
  CHECK(r.rotation_deg == 19.5);
  const ViewRotation bad = measure_view_rotation_or_odometry(
      prev, prev, rig, std::numeric_limits<double>::quiet_NaN(), {}, scratch.view());
  CHECK_FALSE(bad.measured);
  CHECK(bad.why == Error::invalid_argument);
  CHECK(bad.rotation_deg == 0.0);
  // Enough edges: measured.
  const Trial t = trial(5, 20.7, 20.0, 0.0, 0.0, 0.0);
  REQUIRE(t.found);
  CHECK(t.rotation.measured);
}

TEST_CASE("interval matching uses edge lengths and disparities to reject wrong pairings") {
  const StereoRig rig = thesis_rig();
  static MatchScratch scratch;
  // Three edges at known bearings, seen again after a 20 deg turn; in the current image a
  // decoy of the same sign sits 2 px beside each true partner, with a very different length
  // and disparity. Interval consistency alone cannot tell them apart.
  const std::vector<Feature> features{
      {8.0, EdgeSign::positive}, {3.0, EdgeSign::negative}, {-2.0, EdgeSign::positive}};
  std::vector<ImageEdge> prev = image_of(rig, features, 0.0);
  std::vector<ImageEdge> cur = image_of(rig, features, 20.0);
  REQUIRE(prev.size() == 3);
  REQUIRE(cur.size() == 3);
  for (ImageEdge& e : prev) {
    e.length_px = 80.0;
    e.disparity_px = 12.0;
  }
  const std::size_t n = cur.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double b0 = column_bearing_deg(rig, prev[i].column_px);
    const double b1 = column_bearing_deg(rig, cur[i].column_px);
    cur[i].length_px = 78.0;
    cur[i].disparity_px = 12.0 * std::cos(b0 * kDeg) / std::cos(b1 * kDeg);
    cur.push_back({cur[i].column_px + 2.0, cur[i].sign, 20.0, 30.0});
  }
  const auto r = measure_view_rotation(prev, cur, rig, 20.0, {}, scratch.view());
  REQUIRE(r.has_value());
  CHECK(r->rotation_deg == Approx(20.0).margin(1e-6));
  CHECK(r->matched_edges == 3);
}

namespace {

// A room of vertical segments (floor position, first view's frame; heights) and scattered
// texture points, as zero crossings of a left image seen with heading `heading_deg`: each
// segment gives one crossing per row it covers, each texture point one crossing.
struct Segment3 {
  double x_mm, y_mm, z0_mm, z1_mm;
  EdgeSign sign;
};

std::vector<EdgePoint> crossings_of(const StereoRig& rig, const std::vector<Segment3>& room,
                                    const std::vector<Eigen::Vector3d>& texture,
                                    double heading_deg) {
  std::vector<EdgePoint> out;
  const double fx = rig.focal_length_mm / rig.pixel_width_mm;
  const double fy = rig.focal_length_mm / rig.pixel_height_mm;
  const auto image = [&](const RobotPoint& world, double& col, double& row) {
    const RobotPoint p = rotate_about_z(world, -heading_deg);
    if (p.y_mm < 300.0) return false;
    col = rig.left_centre.x_px + fx * p.x_mm / p.y_mm;
    row = rig.left_centre.y_px - fy * (p.z_mm - rig.camera_height_mm) / p.y_mm;
    return col >= 0.0 && col <= rig.image.width - 1.0 && row >= 0.0 &&
           row <= rig.image.height - 1.0;
  };
  for (const Segment3& s : room) {
    for (double z = s.z0_mm; z <= s.z1_mm; z += 20.0) {
      double col = 0.0;
      double row = 0.0;
      if (!image({s.x_mm, s.y_mm, z}, col, row)) continue;
      out.push_back(
          EdgePoint{static_cast<float>(col), static_cast<std::int16_t>(std::lround(row)), s.sign});
    }
  }
  for (const Eigen::Vector3d& t : texture) {
    double col = 0.0;
    double row = 0.0;
    if (!image({t.x(), t.y(), t.z()}, col, row)) continue;
    out.push_back(EdgePoint{static_cast<float>(col), static_cast<std::int16_t>(std::lround(row)),
                            t.x() > 0.0 ? EdgeSign::positive : EdgeSign::negative});
  }
  return out;
}

// `n` segments at random azimuths 6 to 20 ft away with random heights, and `texture` points.
void random_segments(std::uint32_t seed, int n, int texture, std::vector<Segment3>& room,
                     std::vector<Eigen::Vector3d>& points) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> az(-180.0, 180.0);
  std::uniform_real_distribution<double> range(mm(6.0), mm(20.0));
  std::uniform_real_distribution<double> height(0.0, mm(8.0));
  for (int i = 0; i < n; ++i) {
    const double a = az(rng) * kDeg;
    const double r = range(rng);
    double z0 = height(rng);
    double z1 = height(rng);
    if (z1 < z0) std::swap(z0, z1);
    room.push_back({-r * std::sin(a), r * std::cos(a), z0, z1 + mm(1.0),
                    (rng() & 1u) != 0 ? EdgeSign::positive : EdgeSign::negative});
  }
  for (int i = 0; i < texture; ++i) {
    const double a = az(rng) * kDeg;
    const double r = range(rng);
    points.emplace_back(-r * std::sin(a), r * std::cos(a), height(rng));
  }
}

ViewProfile& profile_storage(int which) {
  static std::array<ViewProfile, 3> profiles{};
  return profiles[static_cast<std::size_t>(which)];
}

}  // namespace

TEST_CASE("profile matching recovers a rotation from the zero crossings of any structure") {
  const StereoRig rig = thesis_rig();
  std::vector<Segment3> room;
  std::vector<Eigen::Vector3d> texture;
  random_segments(7u, 80, 3000, room, texture);
  ViewProfile& prev = profile_storage(0);
  ViewProfile& cur = profile_storage(1);
  for (const double truth : {20.0, 18.37, 21.9}) {
    CAPTURE(truth);
    const auto a = crossings_of(rig, room, texture, 40.0);
    const auto b = crossings_of(rig, room, texture, 40.0 + truth);
    REQUIRE(build_view_profile(a, rig, {}, prev).value() > 500u);
    REQUIRE(build_view_profile(b, rig, {}, cur).value() > 500u);
    const auto r = measure_view_rotation_from_profiles(prev, cur, 20.0, {});
    REQUIRE(r.has_value());
    CHECK(r->source == RotationSource::profiles);
    CHECK(r->measured);
    CHECK(r->rotation_deg == Approx(truth).margin(0.05));
    CHECK(r->profile_correlation > 0.8);
    CHECK(r->profile_runner_up < 0.5 * r->profile_correlation);
    CHECK(r->overlap_points > 100.0);
  }
  // Texture alone (no vertical edge at all) is enough.
  room.clear();
  const auto a = crossings_of(rig, room, texture, 0.0);
  const auto b = crossings_of(rig, room, texture, 19.2);
  REQUIRE(build_view_profile(a, rig, {}, prev).has_value());
  REQUIRE(build_view_profile(b, rig, {}, cur).has_value());
  const auto r = measure_view_rotation_from_profiles(prev, cur, 20.5, {});
  REQUIRE(r.has_value());
  CHECK(r->rotation_deg == Approx(19.2).margin(0.05));
}

TEST_CASE("profile matching reports not_found for an empty overlap or repeated structure") {
  const StereoRig rig = thesis_rig();
  ViewProfile& prev = profile_storage(0);
  ViewProfile& cur = profile_storage(1);
  // Nothing at all.
  REQUIRE(build_view_profile({}, rig, {}, prev).value() == 0u);
  REQUIRE(build_view_profile({}, rig, {}, cur).value() == 0u);
  CHECK(measure_view_rotation_from_profiles(prev, cur, 20.0, {}).error() == Error::not_found);
  // Structure only where the views do not overlap (previous: far right, current: far left).
  std::vector<Segment3> room;
  std::vector<Eigen::Vector3d> texture;
  random_segments(11u, 400, 0, room, texture);
  std::vector<EdgePoint> a = crossings_of(rig, room, texture, 0.0);
  std::vector<EdgePoint> b = crossings_of(rig, room, texture, 20.0);
  std::erase_if(a, [&](const EdgePoint& e) { return column_bearing_deg(rig, e.x_px) < 0.0; });
  std::erase_if(b, [&](const EdgePoint& e) { return column_bearing_deg(rig, e.x_px) > 0.0; });
  REQUIRE(build_view_profile(a, rig, {}, prev).value() > 100u);
  REQUIRE(build_view_profile(b, rig, {}, cur).value() > 100u);
  const auto none = measure_view_rotation_from_profiles(prev, cur, 20.0, {});
  REQUIRE_FALSE(none.has_value());
  CHECK(none.error() == Error::not_found);
  // A fence: identical posts every 1.5 deg of azimuth, 10 ft away, so every shift by a
  // multiple of 1.5 deg fits as well as the true one.
  room.clear();
  for (double az = -180.0; az < 180.0; az += 1.5) {
    room.push_back({-mm(10.0) * std::sin(az * kDeg), mm(10.0) * std::cos(az * kDeg), 0.0, mm(6.0),
                    EdgeSign::positive});
  }
  REQUIRE(build_view_profile(crossings_of(rig, room, texture, 0.0), rig, {}, prev).has_value());
  REQUIRE(build_view_profile(crossings_of(rig, room, texture, 20.3), rig, {}, cur).has_value());
  IntervalMatchParams p;
  const auto fence = measure_view_rotation_from_profiles(prev, cur, 20.0, p);
  REQUIRE_FALSE(fence.has_value());
  CHECK(fence.error() == Error::not_found);
  // Without the ambiguity test it would pick one of the posts.
  p.profile.max_runner_up_ratio = 10.0;
  CHECK(measure_view_rotation_from_profiles(prev, cur, 20.0, p).has_value());
}

TEST_CASE("profiles: border and horizontal crossings do not vote, bad input is an error") {
  const StereoRig rig = thesis_rig();
  ViewProfile& prev = profile_storage(0);
  ViewProfile& cur = profile_storage(1);
  const std::vector<EdgePoint> points{
      {100.25f, 50, EdgeSign::positive},  {1.0f, 50, EdgeSign::positive},
      {286.5f, 60, EdgeSign::negative},   {150.0f, 1, EdgeSign::negative},
      {120.0f, 70, EdgeSign::horizontal}, {std::numeric_limits<float>::quiet_NaN(), 3},
      {400.0f, 20, EdgeSign::positive},   {130.0f, 80, EdgeSign::negative}};
  const auto n = build_view_profile(points, rig, {}, prev);
  REQUIRE(n.has_value());
  CHECK(*n == 2u);
  CHECK(prev.points == 2u);
  CHECK(prev.points_border == 3u);
  CHECK(prev.points_horizontal == 1u);
  CHECK(prev.points_invalid == 2u);
  // The votes sum to one per crossing.
  double total = 0.0;
  for (float w : prev.weight) total += static_cast<double>(w);
  CHECK(total == Approx(2.0).epsilon(1e-5));
  // Adding a second scale accumulates; a profile of another layout is refused unchanged.
  REQUIRE(add_to_view_profile(points, rig, {}, prev).value() == 2u);
  CHECK(prev.points == 4u);
  ProfileParams eight;
  eight.elevation_bands = 8;
  CHECK(add_to_view_profile(points, rig, eight, prev).error() == Error::invalid_argument);
  CHECK(prev.points == 4u);
  // Parameters, rig, layouts and odometry.
  ProfileParams bad;
  bad.bin_deg = 0.0;
  CHECK(build_view_profile(points, rig, bad, cur).error() == Error::invalid_argument);
  bad = {};
  bad.elevation_bands = 0;
  CHECK(build_view_profile(points, rig, bad, cur).error() == Error::invalid_argument);
  bad = {};
  bad.spread_deg = 0.01;  // narrower than a bin
  CHECK(build_view_profile(points, rig, bad, cur).error() == Error::invalid_argument);
  StereoRig wide = rig;
  wide.focal_length_mm = 1.0;  // about 140 deg: more bins than a profile holds
  CHECK(build_view_profile(points, wide, {}, cur).error() == Error::invalid_argument);
  StereoRig broken = rig;
  broken.focal_length_mm = 0.0;
  CHECK(build_view_profile(points, broken, {}, cur).error() == Error::invalid_argument);
  REQUIRE(build_view_profile(points, rig, eight, cur).has_value());
  CHECK(measure_view_rotation_from_profiles(prev, cur, 20.0, {}).error() ==
        Error::invalid_argument);
  REQUIRE(build_view_profile(points, rig, {}, cur).has_value());
  CHECK(measure_view_rotation_from_profiles(prev, cur, std::numeric_limits<double>::infinity(), {})
            .error() == Error::invalid_argument);
  ViewProfile& blank = profile_storage(2);
  blank.bins = 0;
  CHECK(measure_view_rotation_from_profiles(prev, blank, 20.0, {}).error() ==
        Error::invalid_argument);
}

TEST_CASE("the turning rotation: edges first, then profiles, then the odometry, no allocation") {
  const StereoRig rig = thesis_rig();
  static MatchScratch scratch;
  ViewProfile& prev = profile_storage(0);
  ViewProfile& cur = profile_storage(1);
  std::vector<Segment3> room;
  std::vector<Eigen::Vector3d> texture;
  random_segments(5u, 60, 2000, room, texture);
  const auto a = crossings_of(rig, room, texture, 0.0);
  const auto b = crossings_of(rig, room, texture, 20.6);
  const std::vector<Feature> features{{2.0, EdgeSign::positive},
                                      {6.0, EdgeSign::negative},
                                      {10.0, EdgeSign::positive},
                                      {15.0, EdgeSign::negative}};
  const std::vector<ImageEdge> edges_prev = image_of(rig, features, 0.0);
  const std::vector<ImageEdge> edges_cur = image_of(rig, features, 20.6);
  REQUIRE(edges_prev.size() == 4);
  REQUIRE(edges_cur.size() == 4);
  ViewRotation from_edges;
  ViewRotation from_profiles;
  ViewRotation from_odometry;
  ViewRotation refused;
  bool built = false;
  MARVEL_REQUIRE_NO_ALLOCATIONS({
    built = build_view_profile(a, rig, {}, prev).has_value() &&
            build_view_profile(b, rig, {}, cur).has_value();
    from_edges = measure_view_rotation_or_odometry(edges_prev, edges_cur, &prev, &cur, rig, 20.0,
                                                   {}, scratch.view());
    from_profiles =
        measure_view_rotation_or_odometry({}, {}, &prev, &cur, rig, 20.0, {}, scratch.view());
    from_odometry =
        measure_view_rotation_or_odometry({}, {}, nullptr, nullptr, rig, 20.0, {}, scratch.view());
    refused = measure_view_rotation_or_odometry({}, {}, &prev, &prev, rig, 20.0, {},
                                                scratch.view());  // same view: no 20 deg shift
  });
  REQUIRE(built);
  CHECK(from_edges.source == RotationSource::edges);
  CHECK(from_edges.rotation_deg == Approx(20.6).margin(1e-6));
  CHECK(from_profiles.source == RotationSource::profiles);
  CHECK(from_profiles.measured);
  CHECK(from_profiles.rotation_deg == Approx(20.6).margin(0.05));
  CHECK(from_odometry.source == RotationSource::odometry);
  CHECK_FALSE(from_odometry.measured);
  CHECK(from_odometry.rotation_deg == 20.0);
  CHECK(refused.source == RotationSource::odometry);
  CHECK_FALSE(refused.measured);
  CHECK(refused.why == Error::not_found);
  CHECK(refused.rotation_deg == 20.0);
  CHECK(refused.overlap_points > 0.0);  // the refused match's figures are kept
}

TEST_CASE("the turning rotation: weak profiles only for a step with a bare view") {
  const StereoRig rig = thesis_rig();
  static MatchScratch scratch;
  static std::array<ViewProfile, 6> p{};
  ViewProfile& bare_prev = p[0];
  ViewProfile& bare_cur = p[1];
  ViewProfile& textured_a = p[2];
  ViewProfile& textured_b = p[3];
  ViewProfile& weak_prev = p[4];
  ViewProfile& weak_cur = p[5];
  // Significant crossings: a bare wall (a few texture points, far too few to overlap), or
  // unrelated textured views (many crossings, no common structure).
  std::vector<Segment3> none;
  std::vector<Eigen::Vector3d> sparse;
  random_segments(11u, 0, 30, none, sparse);
  REQUIRE(build_view_profile(crossings_of(rig, none, sparse, 0.0), rig, {}, bare_prev));
  REQUIRE(build_view_profile(crossings_of(rig, none, sparse, 20.6), rig, {}, bare_cur));
  std::vector<Segment3> room_a, room_b;
  std::vector<Eigen::Vector3d> texture_a, texture_b;
  random_segments(12u, 60, 3000, room_a, texture_a);
  random_segments(13u, 60, 3000, room_b, texture_b);
  REQUIRE(build_view_profile(crossings_of(rig, room_a, texture_a, 0.0), rig, {}, textured_a));
  REQUIRE(build_view_profile(crossings_of(rig, room_b, texture_b, 20.6), rig, {}, textured_b));
  // The weak crossings of the same two headings: the wall's faint texture.
  std::vector<Segment3> faint;
  std::vector<Eigen::Vector3d> speckle;
  random_segments(14u, 0, 6000, faint, speckle);
  REQUIRE(build_view_profile(crossings_of(rig, faint, speckle, 0.0), rig, {}, weak_prev));
  REQUIRE(build_view_profile(crossings_of(rig, faint, speckle, 20.6), rig, {}, weak_cur));
  const IntervalMatchParams params;
  REQUIRE(is_bare_view(bare_prev, params.bare));
  REQUIRE(is_bare_view(bare_cur, params.bare));
  REQUIRE_FALSE(is_bare_view(textured_a, params.bare));
  REQUIRE_FALSE(is_bare_view(textured_b, params.bare));
  const auto step = [&](const ViewProfile& a, const ViewProfile& b, const ViewProfile* wa,
                        const ViewProfile* wb) {
    return measure_view_rotation_or_odometry(TurnViewFeatures{{}, &a, wa},
                                             TurnViewFeatures{{}, &b, wb}, rig, 20.0, params,
                                             scratch.view());
  };
  // Both views bare, or one: the weak profiles measure the step.
  for (const ViewRotation& r : {step(bare_prev, bare_cur, &weak_prev, &weak_cur),
                                step(bare_prev, textured_b, &weak_prev, &weak_cur),
                                step(textured_a, bare_cur, &weak_prev, &weak_cur)}) {
    CHECK(r.measured);
    CHECK(r.source == RotationSource::weak_profiles);
    CHECK(r.rotation_deg == Approx(20.6).margin(0.05));
  }
  // Two textured views whose profiles refuse: their weak profiles are not used.
  const ViewRotation textured = step(textured_a, textured_b, &weak_prev, &weak_cur);
  CHECK_FALSE(textured.measured);
  CHECK(textured.source == RotationSource::odometry);
  // A bare view without weak profiles: the odometry.
  const ViewRotation missing = step(bare_prev, bare_cur, nullptr, &weak_cur);
  CHECK_FALSE(missing.measured);
  CHECK(missing.rotation_deg == 20.0);
  // max_crossings 0 turns the weak profiles off.
  IntervalMatchParams off = params;
  off.bare.max_crossings = 0;
  CHECK_FALSE(is_bare_view(bare_prev, off.bare));
  CHECK_FALSE(measure_view_rotation_or_odometry(TurnViewFeatures{{}, &bare_prev, &weak_prev},
                                                TurnViewFeatures{{}, &bare_cur, &weak_cur}, rig,
                                                20.0, off, scratch.view())
                  .measured);
}

namespace {

/// One step of a turn: measured (its rotation as measured) or not (its odometry rotation).
ViewRotation turn_step(double rotation_deg, bool measured) {
  ViewRotation r;
  r.rotation_deg = rotation_deg;
  r.measured = measured;
  r.source = measured ? RotationSource::edges : RotationSource::odometry;
  return r;
}

}  // namespace

TEST_CASE("loop closure: one unmeasured step of a full turn becomes exact") {
  // 18 steps of a turn with wheel slip; step 7's odometry is 1.3 deg off.
  std::vector<double> truth(18);
  double sum = 0.0;
  for (std::size_t k = 0; k + 1 < truth.size(); ++k) {
    truth[k] = 19.6 + 0.05 * static_cast<double>(k % 5);
    sum += truth[k];
  }
  truth.back() = 360.0 - sum;
  std::vector<ViewRotation> steps;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    steps.push_back(k == 7 ? turn_step(truth[k] + 1.3, false) : turn_step(truth[k], true));
  }
  Result<LoopClosure> c = std::unexpected(Error::not_found);
  MARVEL_REQUIRE_NO_ALLOCATIONS({ c = close_turn_loop(steps, {}); });
  REQUIRE(c.has_value());
  CHECK(c->steps == 18);
  CHECK(c->measured == 17);
  CHECK(c->corrected == 1);
  CHECK(c->consistent);
  CHECK(c->residual_deg == Approx(-1.3).margin(1e-9));
  CHECK(c->max_correction_deg == Approx(1.3).margin(1e-9));
  CHECK(steps[7].rotation_deg == Approx(truth[7]).margin(1e-9));
  CHECK(steps[7].source == RotationSource::loop_closure);
  CHECK_FALSE(steps[7].measured);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (k != 7) CHECK(steps[k].rotation_deg == truth[k]);
  }
}

TEST_CASE("loop closure: several unmeasured steps share the residual by their odometry") {
  // Measured steps sum to 299.1 deg; three unmeasured steps of 10, 20 and 30 deg odometry (60)
  // must fill 60.9 deg: each is scaled by 1.015.
  std::vector<ViewRotation> steps{turn_step(100.0, true), turn_step(10.0, false),
                                  turn_step(100.0, true), turn_step(20.0, false),
                                  turn_step(100.0, true), turn_step(30.0, false)};
  steps[0].rotation_deg = 99.7;
  steps[2].rotation_deg = 99.7;
  steps[4].rotation_deg = 99.7;
  const auto c = close_turn_loop(steps, {});
  REQUIRE(c.has_value());
  CHECK(c->consistent);
  CHECK(c->measured == 3);
  CHECK(c->corrected == 3);
  CHECK(c->residual_deg == Approx(0.9).margin(1e-9));
  CHECK(steps[1].rotation_deg == Approx(10.15).margin(1e-9));
  CHECK(steps[3].rotation_deg == Approx(20.30).margin(1e-9));
  CHECK(steps[5].rotation_deg == Approx(30.45).margin(1e-9));
  CHECK(c->max_correction_deg == Approx(0.45).margin(1e-9));
  double total = 0.0;
  for (const ViewRotation& s : steps) total += s.rotation_deg;
  CHECK(total == Approx(360.0).margin(1e-9));
  CHECK(steps[0].rotation_deg == 99.7);
  // A right turn: the same with every sign flipped.
  std::vector<ViewRotation> right{turn_step(-179.0, true), turn_step(-90.0, false),
                                  turn_step(-90.0, false)};
  LoopClosureParams p;
  p.full_turn_deg = -360.0;
  const auto cr = close_turn_loop(right, p);
  REQUIRE(cr.has_value());
  CHECK(cr->consistent);
  CHECK(right[1].rotation_deg == Approx(-90.5).margin(1e-9));
  CHECK(right[2].rotation_deg == Approx(-90.5).margin(1e-9));
}

TEST_CASE(
    "loop closure: with every step measured the residual is the consistency figure, shared "
    "equally") {
  std::vector<ViewRotation> steps;
  for (int k = 0; k < 18; ++k)
    steps.push_back(turn_step(20.0 + (k % 2 == 0 ? 0.01 : -0.005), true));
  // 9 x 0.01 - 9 x 0.005 = 0.045 deg over a full turn.
  const std::vector<ViewRotation> before = steps;
  LoopClosureParams keep;
  keep.spread_measured_residual = false;
  const auto kept = close_turn_loop(steps, keep);
  REQUIRE(kept.has_value());
  CHECK(kept->consistent);
  CHECK(kept->measured == 18);
  CHECK(kept->corrected == 0);
  CHECK(kept->residual_deg == Approx(-0.045).margin(1e-9));
  CHECK(kept->max_correction_deg == 0.0);
  CHECK(kept->spread_deg == 0.0);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    CHECK(steps[k].rotation_deg == before[k].rotation_deg);
    CHECK(steps[k].source == RotationSource::edges);
  }
  // The default: each step gets an 18th of the residual, and the turn sums to 360 deg.
  const auto c = close_turn_loop(steps, {});
  REQUIRE(c.has_value());
  CHECK(c->consistent);
  CHECK(c->corrected == 0);
  CHECK(c->residual_deg == Approx(-0.045).margin(1e-9));
  CHECK(c->spread_deg == Approx(-0.0025).margin(1e-12));
  double sum = 0.0;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    CHECK(steps[k].rotation_deg == Approx(before[k].rotation_deg - 0.0025).margin(1e-12));
    CHECK(steps[k].measured);
    CHECK(steps[k].source == RotationSource::edges);
    sum += steps[k].rotation_deg;
  }
  CHECK(sum == Approx(360.0).margin(1e-9));
}

TEST_CASE("loop closure: a wrong measurement is reported, and changes nothing") {
  // Every step measured, one of them 4 deg off (a wrong pairing): the residual says so.
  std::vector<ViewRotation> steps(18, turn_step(20.0, true));
  steps[5].rotation_deg = 24.0;
  auto c = close_turn_loop(steps, {});
  REQUIRE(c.has_value());
  CHECK_FALSE(c->consistent);
  CHECK(c->residual_deg == Approx(-4.0).margin(1e-9));
  CHECK(steps[5].rotation_deg == 24.0);
  // The same wrong step with an unmeasured one: the unmeasured step would have to shrink by
  // 4 deg on top of its odometry's error, beyond max_correction_deg (here 3).
  steps[9] = turn_step(20.5, false);
  LoopClosureParams p;
  p.max_correction_deg = 3.0;
  c = close_turn_loop(steps, p);
  REQUIRE(c.has_value());
  CHECK_FALSE(c->consistent);
  CHECK(c->corrected == 0);
  CHECK(c->max_correction_deg == Approx(4.5).margin(1e-9));
  CHECK(steps[9].rotation_deg == 20.5);
  CHECK(steps[9].source == RotationSource::odometry);
  // Within the limit it is applied.
  p.max_correction_deg = 5.0;
  c = close_turn_loop(steps, p);
  REQUIRE(c.has_value());
  CHECK(c->consistent);
  CHECK(steps[9].rotation_deg == Approx(16.0).margin(1e-9));
  // The measured steps leave nothing (or less than nothing) for the unmeasured one.
  std::vector<ViewRotation> over{turn_step(200.0, true), turn_step(170.0, true),
                                 turn_step(20.0, false)};
  c = close_turn_loop(over, {});
  REQUIRE(c.has_value());
  CHECK_FALSE(c->consistent);
  CHECK(over[2].rotation_deg == 20.0);
}

TEST_CASE("loop closure: unusable input is an error") {
  std::vector<ViewRotation> none;
  CHECK(close_turn_loop(none, {}).error() == Error::invalid_argument);
  std::vector<ViewRotation> steps{turn_step(180.0, true), turn_step(180.0, false)};
  steps[0].rotation_deg = std::numeric_limits<double>::quiet_NaN();
  CHECK(close_turn_loop(steps, {}).error() == Error::invalid_argument);
  // An unmeasured step turning the other way (or not at all) has no weight.
  steps[0].rotation_deg = 370.0;
  steps[1].rotation_deg = -10.0;
  CHECK(close_turn_loop(steps, {}).error() == Error::invalid_argument);
  steps[1].rotation_deg = 0.0;
  CHECK(close_turn_loop(steps, {}).error() == Error::invalid_argument);
  steps[1].rotation_deg = 180.0;
  for (const double bad : {0.0, std::numeric_limits<double>::infinity()}) {
    LoopClosureParams p;
    p.full_turn_deg = bad;
    CHECK(close_turn_loop(steps, p).error() == Error::invalid_argument);
  }
  LoopClosureParams p;
  p.max_residual_deg = -1.0;
  CHECK(close_turn_loop(steps, p).error() == Error::invalid_argument);
  p = {};
  p.max_correction_deg = std::numeric_limits<double>::quiet_NaN();
  CHECK(close_turn_loop(steps, p).error() == Error::invalid_argument);
  // The valid call keeps the measured step and makes the unmeasured one the rest.
  steps[0].rotation_deg = 179.0;
  const auto c = close_turn_loop(steps, {});
  REQUIRE(c.has_value());
  CHECK(c->consistent);
  CHECK(steps[0].rotation_deg == 179.0);
  CHECK(steps[1].rotation_deg == Approx(181.0).margin(1e-9));
}

TEST_CASE("the closing step is searched in a window widened by the unmeasured steps before it") {
  const StereoRig rig = thesis_rig();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> az(-180.0, 180.0);
  std::vector<Feature> room;
  for (int i = 0; i < 240; ++i) {
    room.push_back({az(rng), (rng() & 1u) != 0 ? EdgeSign::positive : EdgeSign::negative});
  }
  // The last view of the turn stands 28 deg short of the first one.
  const std::vector<ImageEdge> last = image_of(rig, room, -28.0);
  const std::vector<ImageEdge> first = image_of(rig, room, 0.0);
  // 11 measured steps of 20 deg and 6 unmeasured ones whose odometry says 17.5 deg each (the
  // truth: 16.33): the turn so far is 325 deg by the steps, 332 deg true, so the closing
  // step's prediction (35 deg) is 7 deg off, beyond odometry_tolerance_deg.
  std::vector<ViewRotation> steps;
  for (int k = 0; k < 17; ++k) {
    steps.push_back(k % 3 == 1 ? turn_step(17.5, false) : turn_step(20.0, true));
  }
  REQUIRE(steps.size() == 17);
  static MatchScratch scratch;
  const ViewRotation r = measure_closing_rotation(
      steps, TurnViewFeatures{last}, TurnViewFeatures{first}, rig, {}, {}, scratch.view());
  REQUIRE(r.measured);
  CHECK(r.source == RotationSource::edges);
  CHECK(r.rotation_deg == Approx(28.0).margin(0.01));
  // With every step measured the window stays odometry_tolerance_deg: 28 deg is outside it.
  for (ViewRotation& s : steps) s.measured = true;
  const ViewRotation narrow = measure_closing_rotation(
      steps, TurnViewFeatures{last}, TurnViewFeatures{first}, rig, {}, {}, scratch.view());
  CHECK_FALSE((narrow.measured && std::abs(narrow.rotation_deg - 28.0) < 0.5));
  // Unusable steps: the prediction is not finite, nothing is measured.
  steps[3].rotation_deg = std::numeric_limits<double>::infinity();
  const ViewRotation bad = measure_closing_rotation(
      steps, TurnViewFeatures{last}, TurnViewFeatures{first}, rig, {}, {}, scratch.view());
  CHECK_FALSE(bad.measured);
  CHECK(bad.why == Error::invalid_argument);
}
