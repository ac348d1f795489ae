// Linear clusters by Hough bucketing of point pairs, line pairs, corners, shapes (thesis 5.1).
#include "marvel/core/recognition/lines.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "detail.hpp"

namespace marvel::core::recognition {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr std::uint32_t kMaxThetaBuckets = 360;  // 180 deg / 0.5 deg, the smallest bucket
// First guesses of a direction's theta bucket by its x component (cells of [-1, 1]).
constexpr std::uint32_t kGuessCells = 1024;
// Blocks of points whose smallest y bounds the pairs still to come (find_lines()).
constexpr std::size_t kMaxYBlocks = 256;
constexpr std::size_t kMinYBlock = 16;

struct RankedBucket {
  double votes = 0.0;
  std::uint32_t index = 0;  // theta bucket * n_rho + rho slot: lower is the tie-break order
};

bool ranks_before(const RankedBucket& a, const RankedBucket& b) noexcept {
  return a.votes > b.votes || (a.votes == b.votes && a.index < b.index);
}

}  // namespace

Result<HoughStats> find_lines(std::span<const PlanePoint> points, const RecognitionParams& params,
                              HoughScratch scratch, Bounded<Line>& out) noexcept {
  out.clear();
  const double drho = params.hough_rho_bucket_squares * params.grid_size_ft;
  const double dtheta_deg = params.hough_theta_bucket_deg;
  const double min_d = params.min_pair_distance_squares * params.grid_size_ft;
  const double max_d = params.max_pair_distance_ft;
  const std::size_t capacity = std::min(scratch.buckets.size(), scratch.touched.size());
  if (!std::isfinite(drho) || !(drho > 0.0) || !std::isfinite(dtheta_deg) || dtheta_deg < 0.5 ||
      dtheta_deg > 90.0 || !std::isfinite(min_d) || min_d < 0.0 || !std::isfinite(max_d) ||
      !(max_d >= min_d) || params.top_lines < 1 || params.top_lines > kMaxTopLines) {
    return std::unexpected(Error::invalid_argument);
  }
  const auto n_theta = static_cast<std::uint32_t>(std::ceil(180.0 / dtheta_deg - 1e-9));
  if (n_theta > kMaxThetaBuckets || capacity < 2u * n_theta) {
    return std::unexpected(Error::invalid_argument);
  }
  HoughStats stats;
  stats.points = static_cast<std::uint32_t>(points.size());

  // Bucket boundaries: direction k dtheta, for the sign test of the theta bucket.
  std::array<Point2, kMaxThetaBuckets> boundary{};
  for (std::uint32_t k = 0; k < n_theta; ++k) {
    boundary[k] = {std::cos(k * dtheta_deg * kDeg), std::sin(k * dtheta_deg * kDeg)};
  }
  // A direction u (u_y >= 0) is in the largest bucket k with angle(u) >= k dtheta, decided by
  // the sign test against boundary k (monotonic in k on [0, pi)). The guess by u_x (the bucket
  // of the x component at the centre of its cell) is corrected by the same test, so only the
  // number of tests depends on the guess.
  std::array<std::uint16_t, kGuessCells> guess{};
  {
    std::uint32_t k = n_theta - 1;
    for (std::uint32_t q = 0; q < kGuessCells; ++q) {
      const double ux = -1.0 + (q + 0.5) * (2.0 / kGuessCells);
      while (k > 0 && boundary[k].x_ft < ux) --k;
      guess[q] = static_cast<std::uint16_t>(k);
    }
  }
  const auto theta_bucket = [&](double ux, double uy) {
    const double cell = (ux + 1.0) * (0.5 * kGuessCells);
    std::uint32_t k = guess[cell >= kGuessCells - 1.0 ? kGuessCells - 1
                            : cell > 0.0              ? static_cast<std::uint32_t>(cell)
                                                      : 0u];
    const auto at_least = [&](std::uint32_t b) {
      return boundary[b].x_ft * uy - boundary[b].y_ft * ux >= 0.0;
    };
    while (k + 1 < n_theta && at_least(k + 1)) ++k;
    while (k > 0 && !at_least(k)) --k;
    return k;
  };
  // rho slots: [-R, R] with R the farthest point (no line is farther from the origin), up to
  // the table's capacity; lines beyond are counted as out of range.
  double r_max = 0.0;
  for (const PlanePoint& p : points) r_max = std::max(r_max, std::hypot(p.x_ft, p.y_ft));
  const double half_needed = std::ceil(std::min(r_max, 1.0e9) / drho) + 1.0;
  const std::uint32_t n_rho_cap = static_cast<std::uint32_t>(capacity / n_theta);
  const std::uint32_t n_rho =
      2.0 * half_needed < n_rho_cap ? static_cast<std::uint32_t>(2.0 * half_needed) : n_rho_cap;
  const std::int32_t rho_offset = static_cast<std::int32_t>(n_rho / 2);
  // floor(rho / drho) + rho_offset in [0, n_rho) iff rho / drho in [lowest, highest).
  const double lowest_slot = -static_cast<double>(rho_offset);
  const double highest_slot = static_cast<double>(n_rho) - static_cast<double>(rho_offset);

  std::uint32_t touched = 0;
  const double min2 = min_d * min_d;
  const double max2 = max_d * max_d;
  const auto vote_pair = [&](const PlanePoint& a, const PlanePoint& b) {
    double dx = b.x_ft - a.x_ft;
    double dy = b.y_ft - a.y_ft;
    const double d2 = dx * dx + dy * dy;
    if (d2 < min2 || d2 == 0.0) {
      ++stats.pairs_too_close;
      return;
    }
    if (d2 > max2) {
      ++stats.pairs_too_far;
      return;
    }
    if (dy < 0.0 || (dy == 0.0 && dx < 0.0)) {  // direction into [0, pi)
      dx = -dx;
      dy = -dy;
    }
    const double inv = 1.0 / std::sqrt(d2);
    const double ux = dx * inv;
    const double uy = dy * inv;
    const double rho = a.y_ft * ux - a.x_ft * uy;
    const double slot = rho / drho;
    if (!(slot >= lowest_slot && slot < highest_slot)) {
      ++stats.pairs_out_of_range;
      return;
    }
    // floor(slot) of a small number, by truncation toward zero and a correction below zero.
    auto whole = static_cast<std::int32_t>(slot);
    if (static_cast<double>(whole) > slot) --whole;
    const std::uint32_t index =
        theta_bucket(ux, uy) * n_rho + static_cast<std::uint32_t>(whole + rho_offset);
    HoughBucket& bucket = scratch.buckets[index];
    const double vote = a.weight * b.weight;
    if (bucket.pairs == 0) scratch.touched[touched++] = index;
    bucket.votes += vote;
    bucket.sum_dx += vote * ux;
    bucket.sum_dy += vote * uy;
    bucket.sum_rho += vote * rho;
    ++bucket.pairs;
    ++stats.pairs_voted;
  };
  // Pairs (i, j), j > i, in order. Once every point from j on lies more than max_d above
  // point i (the smallest y of the blocks from j on), the rest of i's pairs are too far: they
  // are counted without being formed. Points in cell order (PointIndex) come in rows of
  // increasing y, so this skips most far pairs. The margin keeps the shortcut exact under
  // rounding (those pairs' computed d2 exceeds max2).
  const std::size_t n = points.size();
  const std::size_t block = std::max(kMinYBlock, (n + kMaxYBlocks - 1) / kMaxYBlocks);
  const std::size_t n_blocks = (n + block - 1) / block;
  std::array<double, kMaxYBlocks + 1> min_y_from{};
  min_y_from[n_blocks] = std::numeric_limits<double>::infinity();
  for (std::size_t b = n_blocks; b-- > 0;) {
    double m = min_y_from[b + 1];
    for (std::size_t k = b * block; k < std::min(n, (b + 1) * block); ++k) {
      m = std::min(m, points[k].y_ft);
    }
    min_y_from[b] = m;
  }
  const double far_gap = max_d * (1.0 + 1e-9);
  for (std::size_t i = 0; i < n; ++i) {
    const PlanePoint& a = points[i];
    std::size_t j = i + 1;
    while (j < n) {
      const std::size_t end = std::min(n, (j / block + 1) * block);
      for (; j < end; ++j) vote_pair(a, points[j]);
      if (j < n && min_y_from[j / block] - a.y_ft > far_gap) {
        stats.pairs_too_far += static_cast<std::uint32_t>(n - j);
        break;
      }
    }
  }
  stats.buckets_used = touched;

  std::array<RankedBucket, kMaxTopLines> top{};
  std::size_t n_top = 0;
  for (std::uint32_t t = 0; t < touched; ++t) {
    const std::uint32_t index = scratch.touched[t];
    detail::insert_top(std::span<RankedBucket>(top), n_top, params.top_lines,
                       RankedBucket{scratch.buckets[index].votes, index}, ranks_before);
  }
  for (std::size_t k = 0; k < n_top; ++k) {
    const HoughBucket& bucket = scratch.buckets[top[k].index];
    Line line;
    line.votes = bucket.votes;
    line.pairs = bucket.pairs;
    line.theta_bucket = top[k].index / n_rho;
    line.rho_bucket = static_cast<std::int32_t>(top[k].index % n_rho) - rho_offset;
    line.theta_rad = std::atan2(bucket.sum_dy, bucket.sum_dx);
    line.rho_ft = bucket.sum_rho / bucket.votes;
    if (line.theta_rad >= kPi) {
      line.theta_rad -= kPi;
      line.rho_ft = -line.rho_ft;
    }
    if (line.theta_rad < 0.0) line.theta_rad = 0.0;
    out.push(line);
  }
  for (std::uint32_t t = 0; t < touched; ++t) scratch.buckets[scratch.touched[t]] = HoughBucket{};
  return stats;
}

std::uint32_t pair_lines(std::span<const Line> lines, const RecognitionParams& params,
                         Bounded<LinePair>& out) noexcept {
  out.clear();
  const double min_angle = params.min_line_pair_angle_deg * kDeg;
  const std::size_t limit = std::min<std::size_t>(params.top_line_pairs, kMaxTopLinePairs);
  std::array<LinePair, kMaxTopLinePairs> top{};
  std::size_t n_top = 0;
  std::uint32_t narrow = 0;
  const auto before = [](const LinePair& a, const LinePair& b) {
    if (a.angle_rad != b.angle_rad) return a.angle_rad > b.angle_rad;
    if (a.first != b.first) return a.first < b.first;
    return a.second < b.second;
  };
  for (std::size_t i = 0; i < lines.size(); ++i) {
    for (std::size_t j = i + 1; j < lines.size(); ++j) {
      const Line& a = lines[i];
      const Line& b = lines[j];
      double angle = std::abs(a.theta_rad - b.theta_rad);
      if (angle > kPi / 2.0) angle = kPi - angle;
      const double det = std::sin(b.theta_rad - a.theta_rad);
      if (angle < min_angle || std::abs(det) < 1e-9) {
        ++narrow;
        continue;
      }
      // n . p = rho for both lines, n = (-sin theta, cos theta).
      const double nax = -std::sin(a.theta_rad);
      const double nay = std::cos(a.theta_rad);
      const double nbx = -std::sin(b.theta_rad);
      const double nby = std::cos(b.theta_rad);
      LinePair pair;
      pair.first = static_cast<std::uint32_t>(i);
      pair.second = static_cast<std::uint32_t>(j);
      pair.angle_rad = angle;
      pair.intersection = {(a.rho_ft * nby - b.rho_ft * nay) / det,
                           (nax * b.rho_ft - nbx * a.rho_ft) / det};
      detail::insert_top(std::span<LinePair>(top), n_top, limit, pair, before);
    }
  }
  for (std::size_t k = 0; k < n_top; ++k) out.push(top[k]);
  return narrow;
}

void corners_of(std::span<const LinePair> pairs, std::span<const Line> lines, Point2 centre_of_mass,
                const RecognitionParams& params, Bounded<Corner>& out) noexcept {
  out.clear();
  const double near = params.com_near_intersection_squares * params.grid_size_ft;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const LinePair& pair = pairs[k];
    if (pair.first >= lines.size() || pair.second >= lines.size()) continue;
    const double t1 = lines[pair.first].theta_rad;
    const double t2 = lines[pair.second].theta_rad;
    const Point2 u1{std::cos(t1), std::sin(t1)};
    const Point2 u2{std::cos(t2), std::sin(t2)};
    const double dot = std::clamp(u1.x_ft * u2.x_ft + u1.y_ft * u2.y_ft, -1.0, 1.0);
    const double phi = std::acos(dot);  // angle between +u1 and +u2
    const std::array<Point2, 4> rays{Point2{u1.x_ft + u2.x_ft, u1.y_ft + u2.y_ft},
                                     Point2{u2.x_ft - u1.x_ft, u2.y_ft - u1.y_ft},
                                     Point2{-u1.x_ft - u2.x_ft, -u1.y_ft - u2.y_ft},
                                     Point2{u1.x_ft - u2.x_ft, u1.y_ft - u2.y_ft}};
    const double vx = centre_of_mass.x_ft - pair.intersection.x_ft;
    const double vy = centre_of_mass.y_ft - pair.intersection.y_ft;
    const bool all_four = !(std::hypot(vx, vy) >= near);
    std::uint8_t quadrant = 0;
    if (!all_four) {
      // v = a u1 + b u2; the signs of a and b name the quadrant.
      const double det = u1.x_ft * u2.y_ft - u1.y_ft * u2.x_ft;
      const double a = (vx * u2.y_ft - vy * u2.x_ft) / det;
      const double b = (u1.x_ft * vy - u1.y_ft * vx) / det;
      quadrant = a >= 0.0 ? (b >= 0.0 ? 0 : 3) : (b >= 0.0 ? 1 : 2);
    }
    for (std::uint8_t q = 0; q < 4; ++q) {
      if (!all_four && q != quadrant) continue;
      Corner c;
      c.at = pair.intersection;
      c.bisector_rad = std::atan2(rays[q].y_ft, rays[q].x_ft);
      c.opening_rad = (q % 2 == 0) ? phi : kPi - phi;
      c.pair = static_cast<std::uint32_t>(k);
      c.quadrant = q;
      c.all_four = all_four;
      out.push(c);
    }
  }
}

Shape shape_of(std::span<const PlanePoint> points) noexcept {
  Shape s;
  s.count = static_cast<std::uint32_t>(points.size());
  double sx = 0.0;
  double sy = 0.0;
  for (const PlanePoint& p : points) {
    s.total_weight += p.weight;
    sx += p.weight * p.x_ft;
    sy += p.weight * p.y_ft;
  }
  if (!(s.total_weight > 0.0)) return s;
  s.centre = {sx / s.total_weight, sy / s.total_weight};
  double cxx = 0.0;
  double cyy = 0.0;
  double cxy = 0.0;
  for (const PlanePoint& p : points) {
    const double dx = p.x_ft - s.centre.x_ft;
    const double dy = p.y_ft - s.centre.y_ft;
    cxx += p.weight * dx * dx;
    cyy += p.weight * dy * dy;
    cxy += p.weight * dx * dy;
  }
  const double mean = 0.5 * (cxx + cyy);
  const double dev = std::hypot(0.5 * (cxx - cyy), cxy);
  const double l_max = mean + dev;
  const double l_min = std::max(mean - dev, 0.0);
  if (l_max > 0.0) s.eccentricity = std::sqrt(std::max(0.0, 1.0 - l_min / l_max));
  double axis = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);
  if (axis < 0.0) axis += kPi;
  if (axis >= kPi) axis -= kPi;
  s.major_axis_rad = axis;
  return s;
}

}  // namespace marvel::core::recognition
