// Tests of split-and-merge and the least-squares 3-D line fit.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <span>
#include <vector>

#include "marvel/core/features/line_fit.hpp"

using namespace marvel::core;
using namespace marvel::core::features;

namespace {
std::vector<Eigen::Vector3d> polyline(std::initializer_list<Eigen::Vector3d> corners, int per_leg,
                                      double wiggle = 0.0) {
  std::vector<Eigen::Vector3d> pts;
  const std::vector<Eigen::Vector3d> c(corners);
  for (std::size_t k = 0; k + 1 < c.size(); ++k) {
    for (int i = 0; i < per_leg; ++i) {
      const double t = static_cast<double>(i) / per_leg;
      Eigen::Vector3d p = c[k] + t * (c[k + 1] - c[k]);
      // Deterministic small deviation orthogonal-ish to the legs.
      p.z() += wiggle * ((i % 3) - 1);
      pts.push_back(p);
    }
  }
  pts.push_back(c.back());
  return pts;
}
}  // namespace

TEST_CASE("fit_line recovers a known 3-D line") {
  std::vector<Eigen::Vector3d> pts;
  const Eigen::Vector3d origin(1.0, -2.0, 3.0);
  const Eigen::Vector3d dir = Eigen::Vector3d(0.2, 0.3, 1.0).normalized();
  for (int i = 0; i < 50; ++i) pts.push_back(origin + (i * 0.7) * dir);
  const auto line = fit_line(pts);
  REQUIRE(line.has_value());
  CHECK(std::abs(line->direction.dot(dir)) == Approx(1.0).epsilon(1e-12));
  CHECK(line->direction.dot(dir) > 0.0);  // oriented first -> last
  CHECK(line->max_distance < 1e-9);
  CHECK((line->at(line->t_min) - pts.front()).norm() < 1e-9);
  CHECK((line->at(line->t_max) - pts.back()).norm() < 1e-9);
}

TEST_CASE("fit_line rejects degenerate and non-finite input") {
  const std::array<Eigen::Vector3d, 1> one{Eigen::Vector3d::Zero()};
  CHECK(fit_line(one).error() == Error::empty_input);
  const std::array<Eigen::Vector3d, 3> same{Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones(),
                                            Eigen::Vector3d::Ones()};
  CHECK(fit_line(same).error() == Error::numeric_failure);
  std::array<Eigen::Vector3d, 3> bad{Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(),
                                     Eigen::Vector3d::Zero()};
  bad[2].x() = std::numeric_limits<double>::quiet_NaN();
  CHECK(fit_line(bad).error() == Error::numeric_failure);
}

TEST_CASE("split-and-merge finds the corner of an L-shaped polyline") {
  const auto pts = polyline({{0, 0, 0}, {10, 0, 0}, {10, 10, 0}}, 20, 0.02);
  std::array<Segment, 16> storage{};
  Bounded<Segment> segs(storage);
  const auto stats = split_and_merge(pts, SplitMergeParams{0.1}, segs);
  REQUIRE(stats.has_value());
  REQUIRE(segs.size() == 2);
  CHECK(segs[0].first == 0);
  CHECK(segs[0].last == 20);  // the corner point
  CHECK(segs[1].first == 20);
  CHECK(segs[1].last == pts.size() - 1);
}

TEST_CASE("split-and-merge: a straight chain stays one segment, a zigzag gives its legs") {
  std::array<Segment, 16> storage{};
  Bounded<Segment> segs(storage);
  const auto straight = polyline({{0, 0, 0}, {5, 5, 5}, {10, 10, 10}}, 15, 0.01);
  REQUIRE(split_and_merge(straight, SplitMergeParams{0.1}, segs).has_value());
  CHECK(segs.size() == 1);

  const auto zigzag = polyline({{0, 0, 0}, {0, 0, 10}, {3, 0, 0}, {6, 0, 10}}, 12);
  REQUIRE(split_and_merge(zigzag, SplitMergeParams{0.1}, segs).has_value());
  REQUIRE(segs.size() == 3);
  CHECK(segs[0].last == 12);
  CHECK(segs[1].last == 24);
  CHECK(segs[2].last == 36);
}

TEST_CASE("split-and-merge: a long leg and a short kink give two segments") {
  const auto pts = polyline({{0, 0, 0}, {0, 0, 30}, {0, 1.5, 31}}, 30, 0.0);
  std::array<Segment, 16> storage{};
  Bounded<Segment> segs(storage);
  const auto stats = split_and_merge(pts, SplitMergeParams{0.05}, segs);
  REQUIRE(stats.has_value());
  REQUIRE(segs.size() == 2);
  CHECK(segs[0].last == 30);
}

TEST_CASE("split-and-merge counts splits it has no room for") {
  const auto zigzag = polyline({{0, 0, 0}, {0, 0, 10}, {3, 0, 0}, {6, 0, 10}}, 12);
  std::array<Segment, 2> storage{};
  Bounded<Segment> segs(storage);
  const auto stats = split_and_merge(zigzag, SplitMergeParams{0.1}, segs);
  REQUIRE(stats.has_value());
  CHECK(segs.size() == 2);
  CHECK(stats->splits_refused >= 1);
  CHECK(segs.dropped() == stats->splits_refused);
}

TEST_CASE("split-and-merge rejects bad arguments") {
  const auto pts = polyline({{0, 0, 0}, {1, 0, 0}}, 4);
  std::array<Segment, 4> storage{};
  Bounded<Segment> segs(storage);
  CHECK(split_and_merge(pts, SplitMergeParams{0.0}, segs).error() == Error::invalid_argument);
  CHECK(split_and_merge(pts, SplitMergeParams{std::numeric_limits<double>::infinity()}, segs)
            .error() == Error::invalid_argument);
  Bounded<Segment> none(std::span<Segment>(storage).first(0));
  CHECK(split_and_merge(pts, SplitMergeParams{0.1}, none).error() == Error::invalid_argument);
  auto bad = pts;
  bad[2].y() = std::numeric_limits<double>::infinity();
  CHECK(split_and_merge(bad, SplitMergeParams{0.1}, segs).error() == Error::numeric_failure);
}

namespace {

// The plain split-and-merge (every segment and every adjacent pair fitted), the reference the
// pruned one must reproduce exactly.
std::vector<Segment> reference_split_and_merge(std::span<const Eigen::Vector3d> points,
                                               double tolerance, std::size_t capacity) {
  const auto error = [&](Segment s) {
    const auto line = fit_line(points.subspan(s.first, s.size()));
    return line ? line->max_distance : 0.0;
  };
  std::vector<Segment> out{{0, static_cast<std::uint32_t>(points.size() - 1)}};
  for (std::size_t k = 0; k < out.size();) {
    const Segment s = out[k];
    if (s.size() < 3 || error(s) <= tolerance || out.size() == capacity) {
      ++k;
      continue;
    }
    const Eigen::Vector3d a = points[s.first];
    Eigen::Vector3d u = points[s.last] - a;
    const double len = u.norm();
    if (len > 0.0) u /= len;
    std::uint32_t at = s.first;
    double best = -1.0;
    for (std::uint32_t i = s.first + 1; i < s.last; ++i) {
      const Eigen::Vector3d q = points[i] - a;
      const double d = len > 0.0 ? (q - q.dot(u) * u).norm() : q.norm();
      if (d > best) {
        best = d;
        at = i;
      }
    }
    out[k] = {s.first, at};
    out.insert(out.begin() + static_cast<std::ptrdiff_t>(k) + 1, Segment{at, s.last});
  }
  while (out.size() > 1) {
    std::size_t pick = out.size();
    double pick_error = tolerance;
    for (std::size_t j = 0; j + 1 < out.size(); ++j) {
      const double e = error({out[j].first, out[j + 1].last});
      if (e <= pick_error && (pick == out.size() || e < pick_error)) {
        pick = j;
        pick_error = e;
      }
    }
    if (pick == out.size()) break;
    out[pick].last = out[pick + 1].last;
    out.erase(out.begin() + static_cast<std::ptrdiff_t>(pick) + 1);
  }
  return out;
}

}  // namespace

namespace {

/// 1-8 straight legs of 2-60 unit steps in random directions, each point with uniform noise of
/// a random amplitude (0.2-1.8): many split decisions close to the tolerance.
std::vector<Eigen::Vector3d> random_polyline(std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> legs(1, 8);
  std::uniform_int_distribution<int> length(2, 60);
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d p(0.0, 0.0, 0.0);
  const double noise = 0.2 + 0.8 * (unit(rng) + 1.0);
  for (int leg = legs(rng); leg > 0; --leg) {
    const Eigen::Vector3d d = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
    for (int i = length(rng); i > 0; --i) {
      p += d;
      points.push_back(p + noise * Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
    }
  }
  return points;
}

}  // namespace

TEST_CASE("split-and-merge gives exactly the segments of fitting every segment and pair") {
  // Random polylines with noise: legs of random direction and length, points about 1 apart,
  // with noise near the tolerance so that many decisions are close.
  std::mt19937 rng(2024u);
  std::array<Segment, 128> storage{};
  std::size_t segments_seen = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const std::vector<Eigen::Vector3d> points = random_polyline(rng);
    if (points.size() < 2) continue;
    for (const double tolerance : {0.5, 1.5, 3.0}) {
      Bounded<Segment> out(storage);
      REQUIRE(split_and_merge(points, SplitMergeParams{tolerance}, out).has_value());
      const std::vector<Segment> expected =
          reference_split_and_merge(points, tolerance, storage.size());
      REQUIRE(out.size() == expected.size());
      for (std::size_t i = 0; i < expected.size(); ++i) {
        CHECK(out[i].first == expected[i].first);
        CHECK(out[i].last == expected[i].last);
      }
      segments_seen += expected.size();
    }
  }
  CHECK(segments_seen > 1000u);
}

TEST_CASE("split-and-merge's axes are fit_line's, bit for bit, and leave the segments unchanged") {
  std::mt19937 rng(77u);
  std::array<Segment, 128> plain_storage{};
  std::array<Segment, 128> storage{};
  std::vector<double> axes(kAxisValues * storage.size());
  std::size_t known = 0;
  std::size_t unknown = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const std::vector<Eigen::Vector3d> points = random_polyline(rng);
    if (points.size() < 2) continue;
    for (const double tolerance : {0.5, 1.5, 3.0}) {
      Bounded<Segment> plain(plain_storage);
      Bounded<Segment> out(storage);
      REQUIRE(split_and_merge(points, SplitMergeParams{tolerance}, plain).has_value());
      REQUIRE(split_and_merge(points, SplitMergeParams{tolerance}, out, axes).has_value());
      REQUIRE(out.size() == plain.size());
      for (std::size_t k = 0; k < out.size(); ++k) {
        CHECK(out[k].first == plain[k].first);
        CHECK(out[k].last == plain[k].last);
        const std::span<const double> axis =
            std::span<const double>(axes).subspan(kAxisValues * k, kAxisValues);
        const std::span<const Eigen::Vector3d> piece =
            std::span<const Eigen::Vector3d>(points).subspan(out[k].first, out[k].size());
        if (std::isnan(axis[0])) {
          ++unknown;
          CHECK_FALSE(line_extent(piece, axis).has_value());
          continue;
        }
        ++known;
        const auto line = fit_line(piece);
        const auto extent = line_extent(piece, axis);
        REQUIRE(line.has_value());
        REQUIRE(extent.has_value());
        CHECK(extent->centroid == line->centroid);
        CHECK(extent->direction == line->direction);
        CHECK(extent->t_min == line->t_min);
        CHECK(extent->t_max == line->t_max);
      }
    }
  }
  CHECK(known > 500u);
  CHECK(unknown > 0u);
  // Too small a span is not used (and not written).
  std::vector<double> small(kAxisValues * 4, 7.0);
  const std::vector<Eigen::Vector3d> chain = polyline({{0, 0, 0}, {10, 0, 0}, {10, 10, 0}}, 10);
  Bounded<Segment> out(storage);
  REQUIRE(split_and_merge(chain, SplitMergeParams{0.5}, out, small).has_value());
  CHECK(out.size() == 2);
  for (const double v : small) CHECK(v == 7.0);
}
