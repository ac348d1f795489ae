// Tests of initial alignment (thesis 5.1): Hough lines, line pairs, bisector quadrants, the
// ellipse fit and feasibility check, corner alignment and ranking.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "marvel/core/recognition/alignment.hpp"
#include "marvel/core/recognition/lines.hpp"
#include "recognition_fixtures.hpp"

using namespace marvel::core;
using namespace marvel::core::recognition;
using marvel::test::angle_gap;
using marvel::test::deg;
using marvel::test::plane_points;
using marvel::test::recognition_workspace;

namespace {

HoughScratch hough_scratch() {
  auto& ws = recognition_workspace();
  return {ws.hough_buckets, ws.hough_touched};
}

// An L-shaped room corner at (0.5, 0.5) scaled by g: a wall of `nx` squares along x and one of
// `ny` squares along y (sharing the corner square).
std::vector<std::pair<double, double>> l_room(int nx, int ny, double g) {
  std::vector<std::pair<double, double>> xy;
  for (int i = 0; i < nx; ++i) xy.push_back({(i + 0.5) * g, 0.5 * g});
  for (int j = 1; j < ny; ++j) xy.push_back({0.5 * g, (j + 0.5) * g});
  return xy;
}

// Votes of the pairs lying exactly on a line through the listed points, counted directly.
double pair_votes(const std::vector<PlanePoint>& on_line, double min_d, double max_d) {
  double votes = 0.0;
  for (std::size_t i = 0; i < on_line.size(); ++i) {
    for (std::size_t j = i + 1; j < on_line.size(); ++j) {
      const double d =
          std::hypot(on_line[i].x_ft - on_line[j].x_ft, on_line[i].y_ft - on_line[j].y_ft);
      if (d >= min_d && d <= max_d) votes += on_line[i].weight * on_line[j].weight;
    }
  }
  return votes;
}

}  // namespace

TEST_CASE("hough: the two walls of an L-shaped room are the top lines, at grids 0.5 to 3 ft") {
  for (double g : {0.5, 1.0, 2.0, 3.0}) {
    CAPTURE(g);
    RecognitionParams p;
    p.grid_size_ft = g;
    p.max_pair_distance_ft = 10.0 * g;  // keep the same pairs at every grid
    const auto points = plane_points(l_room(13, 9, g));
    FixedVector<Line, kMaxTopLines> lines;
    const auto stats = find_lines(points, p, hough_scratch(), lines);
    REQUIRE(stats.has_value());
    REQUIRE(lines.size() == 10);
    const std::size_t n = points.size();
    CHECK(stats->pairs_too_close + stats->pairs_too_far + stats->pairs_out_of_range +
              stats->pairs_voted ==
          n * (n - 1) / 2);
    CHECK(stats->pairs_out_of_range == 0);

    std::vector<PlanePoint> x_wall(points.begin(), points.begin() + 13);
    std::vector<PlanePoint> y_wall{points[0]};
    y_wall.insert(y_wall.end(), points.begin() + 13, points.end());
    const double min_d = 1.1 * g;
    const double max_d = 10.0 * g;
    // The x wall y = 0.5 g: theta 0, rho = 0.5 g (n = (0, 1)).
    CHECK(lines[0].votes == Approx(pair_votes(x_wall, min_d, max_d)));
    CHECK(lines[0].theta_rad == Approx(0.0).margin(1e-12));
    CHECK(lines[0].rho_ft == Approx(0.5 * g));
    CHECK(lines[0].theta_bucket == 0);
    CHECK(lines[0].rho_bucket == 0);
    // The y wall x = 0.5 g: theta 90 deg, rho = -0.5 g (n = (-1, 0)).
    CHECK(lines[1].votes == Approx(pair_votes(y_wall, min_d, max_d)));
    CHECK(lines[1].theta_rad == Approx(deg(90.0)));
    CHECK(lines[1].rho_ft == Approx(-0.5 * g));
    CHECK(lines[1].theta_bucket == 18);
    CHECK(lines[1].rho_bucket == -1);
    // Every other bucket holds far fewer votes (diagonals between the walls).
    for (std::size_t k = 2; k < lines.size(); ++k) {
      CHECK(lines[k].votes < 0.25 * lines[1].votes);
      CHECK(lines[k].votes <= lines[k - 1].votes);
    }
  }
}

TEST_CASE("hough: model votes are products of weights, pair distances are limited to 1.1-10") {
  RecognitionParams p;
  // Weights: the y wall counts half, so its pairs vote 0.25 (the corner pairs 0.5).
  auto xy = l_room(13, 9, 1.0);
  std::vector<double> w(xy.size(), 1.0);
  for (std::size_t i = 13; i < xy.size(); ++i) w[i] = 0.5;
  const auto points = plane_points(xy, w);
  FixedVector<Line, kMaxTopLines> lines;
  REQUIRE(find_lines(points, p, hough_scratch(), lines).has_value());
  std::vector<PlanePoint> y_wall{points[0]};
  y_wall.insert(y_wall.end(), points.begin() + 13, points.end());
  CHECK(lines[1].theta_rad == Approx(deg(90.0)));
  CHECK(lines[1].votes == Approx(pair_votes(y_wall, 1.1, 10.0)));
  CHECK(lines[1].pairs == 28);  // 8 wall squares and the corner: pairs 2-8 apart

  // Adjacent squares (1 ft) never vote; squares 11 ft apart neither.
  const auto two = plane_points({{0.5, 0.5}, {1.5, 0.5}});
  const auto far = plane_points({{0.5, 0.5}, {11.5, 0.5}});
  auto stats = find_lines(two, p, hough_scratch(), lines);
  REQUIRE(stats.has_value());
  CHECK(stats->pairs_too_close == 1);
  CHECK(lines.empty());
  stats = find_lines(far, p, hough_scratch(), lines);
  REQUIRE(stats.has_value());
  CHECK(stats->pairs_too_far == 1);
  CHECK(lines.empty());
}

TEST_CASE("hough: bad bucket sizes and distances are rejected") {
  FixedVector<Line, kMaxTopLines> lines;
  const auto points = plane_points(l_room(5, 5, 1.0));
  RecognitionParams p;
  p.hough_theta_bucket_deg = 0.0;
  CHECK(find_lines(points, p, hough_scratch(), lines).error() ==
        marvel::core::Error::invalid_argument);
  p = {};
  p.hough_rho_bucket_squares = std::nan("");
  CHECK(!find_lines(points, p, hough_scratch(), lines).has_value());
  p = {};
  CHECK(!find_lines(points, p, HoughScratch{}, lines).has_value());
}

TEST_CASE("line pairs: ranked by angle, pairs under 20 deg dropped, intersections exact") {
  RecognitionParams p;
  // Lines through (2, 3) at 0, 30, 90 and 100 deg (rho = n . (2, 3), n = (-sin, cos)).
  std::vector<Line> lines;
  for (double t : {0.0, 30.0, 90.0, 100.0}) {
    Line l;
    l.theta_rad = deg(t);
    l.rho_ft = -std::sin(deg(t)) * 2.0 + std::cos(deg(t)) * 3.0;
    lines.push_back(l);
  }
  FixedVector<LinePair, kMaxTopLinePairs> pairs;
  const std::uint32_t narrow = pair_lines(lines, p, pairs);
  CHECK(narrow == 1);  // 90 and 100 deg
  REQUIRE(pairs.size() == 5);
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> order{
      {0, 2}, {0, 3}, {1, 3}, {1, 2}, {0, 1}};  // 90, 80, 70, 60, 30 deg
  const std::vector<double> angles{90.0, 80.0, 70.0, 60.0, 30.0};
  for (std::size_t k = 0; k < order.size(); ++k) {
    CAPTURE(k);
    CHECK(pairs[k].first == order[k].first);
    CHECK(pairs[k].second == order[k].second);
    CHECK(pairs[k].angle_rad == Approx(deg(angles[k])));
    CHECK(pairs[k].intersection.x_ft == Approx(2.0));
    CHECK(pairs[k].intersection.y_ft == Approx(3.0));
  }
  p.top_line_pairs = 2;
  pair_lines(lines, p, pairs);
  CHECK(pairs.size() == 2);
  p.min_line_pair_angle_deg = 75.0;
  CHECK(pair_lines(lines, p, pairs) == 4);
}

TEST_CASE("corners: the bisector ray lies in the quadrant of the centre of mass") {
  RecognitionParams p;
  // Lines at 0 and 60 deg crossing at the origin.
  std::vector<Line> lines(2);
  lines[0].theta_rad = 0.0;
  lines[1].theta_rad = deg(60.0);
  FixedVector<LinePair, kMaxTopLinePairs> pairs;
  pair_lines(lines, p, pairs);
  REQUIRE(pairs.size() == 1);
  struct Case {
    Point2 com;
    double bisector_deg;
    double opening_deg;
    std::uint8_t quadrant;
  };
  for (const Case& c : {Case{{5.0, 1.0}, 30.0, 60.0, 0}, Case{{-5.0, 1.0}, 120.0, 120.0, 1},
                        Case{{-3.0, -1.0}, -150.0, 60.0, 2}, Case{{0.0, -3.0}, -60.0, 120.0, 3}}) {
    CAPTURE(c.com.x_ft, c.com.y_ft);
    FixedVector<Corner, kMaxCorners> corners;
    corners_of(pairs.items(), lines, c.com, p, corners);
    REQUIRE(corners.size() == 1);
    CHECK(corners[0].quadrant == c.quadrant);
    CHECK(angle_gap(corners[0].bisector_rad, deg(c.bisector_deg)) < 1e-9);
    CHECK(corners[0].opening_rad == Approx(deg(c.opening_deg)));
    CHECK_FALSE(corners[0].all_four);
  }
}

TEST_CASE("corners: a centre of mass near the intersection gives all four directions") {
  RecognitionParams p;
  std::vector<Line> lines(2);
  lines[0].theta_rad = 0.0;
  lines[1].theta_rad = deg(60.0);
  FixedVector<LinePair, kMaxTopLinePairs> pairs;
  pair_lines(lines, p, pairs);
  FixedVector<Corner, kMaxCorners> corners;
  corners_of(pairs.items(), lines, {0.3, 0.2}, p, corners);  // 0.36 ft < 1.5 squares
  REQUIRE(corners.size() == 4);
  const std::vector<double> bisectors{30.0, 120.0, -150.0, -60.0};
  for (std::size_t q = 0; q < 4; ++q) {
    CHECK(corners[q].all_four);
    CHECK(corners[q].quadrant == q);
    CHECK(angle_gap(corners[q].bisector_rad, deg(bisectors[q])) < 1e-9);
  }
  // The threshold scales with the grid: at a 0.2 ft grid the same point is far enough.
  p.grid_size_ft = 0.2;
  corners_of(pairs.items(), lines, {0.3, 0.2}, p, corners);
  CHECK(corners.size() == 1);
}

TEST_CASE("shape: eccentricity and major axis of the fitted ellipse") {
  // A 21 x 11 block of unit squares: variances (21^2 - 1) / 12 and (11^2 - 1) / 12.
  std::vector<std::pair<double, double>> block;
  for (int i = 0; i < 21; ++i)
    for (int j = 0; j < 11; ++j) block.push_back({i * 1.0, j * 1.0});
  Shape s = shape_of(plane_points(block));
  CHECK(s.centre.x_ft == Approx(10.0));
  CHECK(s.centre.y_ft == Approx(5.0));
  CHECK(s.eccentricity == Approx(std::sqrt(1.0 - 120.0 / 440.0)));
  CHECK(s.major_axis_rad == Approx(0.0).margin(1e-12));
  CHECK(s.count == 231);
  // Rotated by 30 deg the axis follows.
  std::vector<std::pair<double, double>> rotated;
  const Transform2 r{4.0, -2.0, deg(30.0)};
  for (const auto& [x, y] : block) {
    const Point2 q = apply(r, {x, y});
    rotated.push_back({q.x_ft, q.y_ft});
  }
  s = shape_of(plane_points(rotated));
  CHECK(s.major_axis_rad == Approx(deg(30.0)));
  CHECK(s.eccentricity == Approx(std::sqrt(1.0 - 120.0 / 440.0)));
  // A square block is round; weights move the centre of mass.
  std::vector<std::pair<double, double>> square;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) square.push_back({i * 1.0, j * 1.0});
  CHECK(shape_of(plane_points(square)).eccentricity == Approx(0.0).margin(1e-6));
  const Shape two = shape_of(plane_points({{0.0, 0.0}, {4.0, 0.0}}, {3.0, 1.0}));
  CHECK(two.centre.x_ft == Approx(1.0));
  CHECK(two.total_weight == Approx(4.0));
  CHECK(two.eccentricity == Approx(1.0));
}

TEST_CASE("feasibility: elongated sets need major axes within 45 deg") {
  RecognitionParams p;
  Shape data;
  data.eccentricity = 0.9;
  data.major_axis_rad = deg(10.0);
  Shape model;
  model.eccentricity = 0.8;
  model.major_axis_rad = deg(100.0);
  // Rotation brings the model axis to 100 + r; axes are undirected.
  CHECK(feasible_rotation(data, model, deg(-90.0), p));
  CHECK(feasible_rotation(data, model, deg(-46.0), p));        // 44 deg apart
  CHECK_FALSE(feasible_rotation(data, model, deg(-44.0), p));  // 46 deg apart
  CHECK(feasible_rotation(data, model, deg(90.0), p));         // 180 deg: the same axis
  CHECK_FALSE(feasible_rotation(data, model, deg(0.0), p));
  // Not elongated (0.7 is not above 0.7): any rotation is feasible.
  model.eccentricity = 0.7;
  CHECK(feasible_rotation(data, model, deg(0.0), p));
  model.eccentricity = 0.8;
  data.eccentricity = 0.3;
  CHECK(feasible_rotation(data, model, deg(0.0), p));
}

TEST_CASE("alignment: corners map onto each other, angle agreement ranks, mismatches drop") {
  const Transform2 truth{3.0, -1.5, deg(35.0)};
  Corner model_corner;
  model_corner.at = {2.0, 4.0};
  model_corner.bisector_rad = deg(80.0);
  model_corner.opening_rad = deg(90.0);
  Corner data_corner = model_corner;
  data_corner.at = apply(truth, model_corner.at);
  data_corner.bisector_rad = model_corner.bisector_rad + truth.theta_rad;
  const Transform2 t = align_corners(data_corner, model_corner);
  CHECK(t.x_ft == Approx(truth.x_ft));
  CHECK(t.y_ft == Approx(truth.y_ft));
  CHECK(t.theta_rad == Approx(truth.theta_rad));

  RecognitionParams p;
  SetFeatures data;
  SetFeatures model;
  data.corners.push(data_corner);
  Corner off = data_corner;  // agrees within 4 deg
  off.opening_rad = deg(86.0);
  data.corners.push(off);
  Corner wrong = data_corner;  // 12 deg apart: not a match
  wrong.opening_rad = deg(102.0);
  data.corners.push(wrong);
  model.corners.push(model_corner);
  FixedVector<InitialAlignment, kMaxTopAlignments> out;
  auto& ws = recognition_workspace();
  const AlignmentStats stats = initial_alignments(data, model, p, ws.alignment_candidates, out);
  CHECK(stats.combinations == 3);
  CHECK(stats.angle_mismatch == 1);
  CHECK(stats.feasible == 2);
  REQUIRE(out.size() == 2);
  CHECK(out[0].data_corner == 0);
  CHECK(out[0].angle_difference_rad == Approx(0.0).margin(1e-12));
  CHECK(out[1].data_corner == 1);
  CHECK(out[1].angle_difference_rad == Approx(deg(4.0)));
  // Elongated sets whose axes the alignment would cross at 90 deg: infeasible.
  data.shape.eccentricity = model.shape.eccentricity = 0.95;
  data.shape.major_axis_rad = 0.0;
  model.shape.major_axis_rad = deg(90.0) - truth.theta_rad;
  const AlignmentStats crossed = initial_alignments(data, model, p, ws.alignment_candidates, out);
  CHECK(crossed.infeasible == 2);
  CHECK(out.empty());
  // Duplicate suppression (optional) keeps one of two identical alignments.
  data.shape.eccentricity = 0.0;
  p.duplicate_alignment_squares = 1.0;
  p.duplicate_alignment_deg = 5.0;
  const AlignmentStats deduped = initial_alignments(data, model, p, ws.alignment_candidates, out);
  CHECK(deduped.duplicates == 1);
  CHECK(out.size() == 1);
}

TEST_CASE("alignment: more than the thesis' ten alignments can be kept, up to the bound") {
  // Real laser data has many accidental corners; a caller may keep up to kMaxTopAlignments.
  STATIC_REQUIRE(kMaxTopAlignments >= 40);
  RecognitionParams p;
  p.top_alignments = 40;
  REQUIRE(validate(p).has_value());
  SetFeatures data;
  SetFeatures model;
  Corner model_corner;
  model_corner.at = {0.0, 0.0};
  model_corner.bisector_rad = deg(45.0);
  model_corner.opening_rad = deg(90.0);
  model.corners.push(model_corner);
  for (int k = 0; k < 48; ++k) {  // 48 distinct translations, 3 ft apart
    Corner c = model_corner;
    c.at = {3.0 * k, 0.0};
    data.corners.push(c);
  }
  REQUIRE(data.corners.size() == 48);
  FixedVector<InitialAlignment, kMaxTopAlignments> out;
  auto& ws = recognition_workspace();
  const AlignmentStats stats = initial_alignments(data, model, p, ws.alignment_candidates, out);
  CHECK(stats.feasible == 48);
  CHECK(stats.kept == 40);
  REQUIRE(out.size() == 40);
  CHECK(out[39].model_to_data.x_ft == Approx(3.0 * 39));
  p.top_alignments = static_cast<std::uint32_t>(kMaxTopAlignments) + 1;
  CHECK(!validate(p).has_value());
}

TEST_CASE("features: an L-shaped room gives one corner pointing into the room") {
  RecognitionParams p;
  // Two walls and a few points inside, so the centre of mass is away from the corner.
  auto xy = l_room(13, 9, 1.0);
  for (int k = 0; k < 6; ++k) xy.push_back({4.5 + k, 5.5});
  SetFeatures f;
  REQUIRE(compute_features(plane_points(xy), p, hough_scratch(), f).has_value());
  REQUIRE(!f.corners.empty());
  // The best pair is the two walls (90 deg), crossing at (0.5, 0.5); the ray points at 45 deg.
  REQUIRE(!f.pairs.empty());
  CHECK(f.pairs[0].angle_rad == Approx(deg(90.0)).margin(deg(3.0)));
  CHECK(f.corners[0].at.x_ft == Approx(0.5).margin(0.3));
  CHECK(f.corners[0].at.y_ft == Approx(0.5).margin(0.3));
  CHECK(angle_gap(f.corners[0].bisector_rad, deg(45.0)) < deg(3.0));
}
