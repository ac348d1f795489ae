// Pavlidis split-and-merge and orthogonal least-squares 3-D line fits (thesis 2.3.4).
#include "marvel/core/features/line_fit.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

namespace marvel::core::features {
namespace {

constexpr int kPowerIterations = 64;
constexpr std::size_t kMaxCachedPairs = 256;  // merge-phase pair errors kept on the stack

bool all_finite(std::span<const Eigen::Vector3d> points) noexcept {
  for (const Eigen::Vector3d& p : points) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) return false;
  }
  return true;
}

// The least-squares line's centroid and unit direction (oriented from the first point towards
// the last). Caller: at least two finite points. False for coincident points.
bool principal_axis(std::span<const Eigen::Vector3d> points, Eigen::Vector3d& centroid,
                    Eigen::Vector3d& direction) noexcept {
  const double n = static_cast<double>(points.size());
  centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centroid += p;
  centroid /= n;
  // The scatter sum of q q^T: its six distinct entries (q_i q_j = q_j q_i exactly).
  double sxx = 0.0;
  double sxy = 0.0;
  double sxz = 0.0;
  double syy = 0.0;
  double syz = 0.0;
  double szz = 0.0;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = p - centroid;
    sxx += q.x() * q.x();
    sxy += q.x() * q.y();
    sxz += q.x() * q.z();
    syy += q.y() * q.y();
    syz += q.y() * q.z();
    szz += q.z() * q.z();
  }
  Eigen::Matrix3d scatter;
  scatter << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
  if (!(scatter.trace() > 0.0)) return false;  // coincident
  // Start from the chord: close to the principal axis for a chain of points along a line.
  Eigen::Vector3d v = points.back() - points.front();
  if (!(v.squaredNorm() > 0.0)) v = Eigen::Vector3d(1.0, 1.0, 1.0);
  v.normalize();
  for (int i = 0; i < kPowerIterations; ++i) {
    const Eigen::Vector3d next = scatter * v;
    const double norm = next.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) break;
    const Eigen::Vector3d u = next / norm;
    const double change = (u - v).squaredNorm();
    v = u;
    if (change < 1e-24) break;  // converged to double precision
  }
  // Orient the direction from the first point towards the last (deterministic sign).
  if (v.dot(points.back() - points.front()) < 0.0) v = -v;
  direction = v;
  return true;
}

// Fit without the finiteness scan (callers have checked).
Result<Line3> fit_checked(std::span<const Eigen::Vector3d> points) noexcept {
  if (points.size() < 2) return std::unexpected(Error::empty_input);
  const double n = static_cast<double>(points.size());
  Eigen::Vector3d centroid;
  Eigen::Vector3d v;
  if (!principal_axis(points, centroid, v)) return std::unexpected(Error::numeric_failure);
  Line3 line;
  line.centroid = centroid;
  line.direction = v;
  double sum_sq = 0.0;
  bool first = true;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = p - centroid;
    const double t = q.dot(v);
    const double dist = (q - t * v).norm();
    sum_sq += dist * dist;
    if (dist > line.max_distance) line.max_distance = dist;
    if (first || t < line.t_min) line.t_min = t;
    if (first || t > line.t_max) line.t_max = t;
    first = false;
  }
  line.rms_distance = std::sqrt(sum_sq / n);
  return line;
}

// Largest orthogonal deviation of the segment's points from its least-squares line (0 for
// fewer than two or coincident points): fit_checked's max_distance, without its other figures.
// The square root of the largest squared distance is the largest distance exactly (the root is
// correctly rounded and monotonic).
// `fitted` tells whether centroid and v hold the segment's least-squares axis.
double fit_error(std::span<const Eigen::Vector3d> points, Segment s, Eigen::Vector3d& centroid,
                 Eigen::Vector3d& v, bool& fitted) noexcept {
  fitted = false;
  const std::span<const Eigen::Vector3d> p = points.subspan(s.first, s.size());
  if (p.size() < 2) return 0.0;
  if (!principal_axis(p, centroid, v)) return 0.0;
  fitted = true;
  double max_sq = 0.0;
  for (const Eigen::Vector3d& x : p) {
    const Eigen::Vector3d q = x - centroid;
    const double sq = (q - q.dot(v) * v).squaredNorm();
    if (sq > max_sq) max_sq = sq;
  }
  return std::sqrt(max_sq);
}

// Index of the interior point farthest from the chord of segment s (s.first if none).
std::uint32_t farthest_from_chord(std::span<const Eigen::Vector3d> points, Segment s) noexcept {
  const Eigen::Vector3d a = points[s.first];
  Eigen::Vector3d u = points[s.last] - a;
  const double len = u.norm();
  const bool degenerate = !(len > 0.0);
  if (!degenerate) u /= len;
  std::uint32_t best = s.first;
  double best_dist = -1.0;
  for (std::uint32_t i = s.first + 1; i < s.last; ++i) {
    const Eigen::Vector3d q = points[i] - a;
    const double dist = degenerate ? q.norm() : (q - q.dot(u) * u).norm();
    if (dist > best_dist) {
      best_dist = dist;
      best = i;
    }
  }
  return best;
}

// Whether no straight line passes within `tolerance` of all three points a, b, c, so that no
// fit of a point set containing them is within tolerance: the best line for three points stays
// half the triangle's smallest altitude from one of them (in 3-D too: projecting onto the
// triangle's plane shortens every distance). A relative margin of 1e-9 keeps rounding on the
// safe side, so the verdict never contradicts an exact fit.
bool certainly_beyond(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                      double tolerance) noexcept {
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const double twice_area = ab.cross(ac).norm();
  const double ab_len = ab.norm();
  const double ac_len = ac.norm();
  const double bc_len = (c - b).norm();
  double longest = ab_len > ac_len ? ab_len : ac_len;
  if (bc_len > longest) longest = bc_len;
  if (!(longest > 0.0)) return false;
  return 0.5 * (twice_area / longest) > tolerance * (1.0 + 1e-9);
}

// Inserts `s` at position k of `out` (room has been checked).
void insert_at(Bounded<Segment>& out, std::size_t k, Segment s) noexcept {
  out.push(s);
  for (std::size_t i = out.size() - 1; i > k; --i) out[i] = out[i - 1];
  out[k] = s;
}

void erase_at(Bounded<Segment>& out, std::size_t k) noexcept {
  for (std::size_t i = k; i + 1 < out.size(); ++i) out[i] = out[i + 1];
  out.truncate(out.size() - 1);
}

// The optional per-segment axes of split_and_merge: kAxisValues doubles per segment (centroid,
// direction), NaN in the first for a segment whose axis is not known.
class Axes {
 public:
  Axes(std::span<double> values, std::size_t capacity) noexcept
      : values_(values.size() >= kAxisValues * capacity ? values : std::span<double>{}) {}

  void set(std::size_t k, const Eigen::Vector3d& centroid, const Eigen::Vector3d& v) noexcept {
    if (values_.empty()) return;
    double* a = &values_[kAxisValues * k];
    a[0] = centroid.x();
    a[1] = centroid.y();
    a[2] = centroid.z();
    a[3] = v.x();
    a[4] = v.y();
    a[5] = v.z();
  }
  void forget(std::size_t k) noexcept {
    if (!values_.empty()) values_[kAxisValues * k] = std::numeric_limits<double>::quiet_NaN();
  }
  // Segment k was inserted before the old k (of `size` segments now): entries k.. move up.
  void inserted(std::size_t k, std::size_t size) noexcept {
    if (values_.empty()) return;
    for (std::size_t i = size - 1; i > k; --i) copy(i - 1, i);
    forget(k);
  }
  // Segment k was erased (of `size` segments before): entries k + 1.. move down.
  void erased(std::size_t k, std::size_t size) noexcept {
    if (values_.empty()) return;
    for (std::size_t i = k; i + 1 < size; ++i) copy(i + 1, i);
  }

 private:
  void copy(std::size_t from, std::size_t to) noexcept {
    for (std::size_t c = 0; c < kAxisValues; ++c) {
      values_[kAxisValues * to + c] = values_[kAxisValues * from + c];
    }
  }
  std::span<double> values_;
};

}  // namespace

Result<Line3> fit_line(std::span<const Eigen::Vector3d> points) noexcept {
  if (points.size() < 2) return std::unexpected(Error::empty_input);
  if (!all_finite(points)) return std::unexpected(Error::numeric_failure);
  return fit_checked(points);
}

Result<LineExtent> line_extent(std::span<const Eigen::Vector3d> points,
                               std::span<const double> axis) noexcept {
  if (points.size() < 2 || axis.size() < kAxisValues) return std::unexpected(Error::empty_input);
  LineExtent line;
  line.centroid = Eigen::Vector3d(axis[0], axis[1], axis[2]);
  line.direction = Eigen::Vector3d(axis[3], axis[4], axis[5]);
  if (!line.centroid.allFinite() || !line.direction.allFinite()) {
    return std::unexpected(Error::numeric_failure);
  }
  // As fit_checked computes them.
  bool first = true;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = p - line.centroid;
    const double t = q.dot(line.direction);
    if (first || t < line.t_min) line.t_min = t;
    if (first || t > line.t_max) line.t_max = t;
    first = false;
  }
  return line;
}

Result<SplitMergeStats> split_and_merge(std::span<const Eigen::Vector3d> points,
                                        const SplitMergeParams& params,
                                        Bounded<Segment>& out) noexcept {
  return split_and_merge(points, params, out, std::span<double>{});
}

Result<SplitMergeStats> split_and_merge(std::span<const Eigen::Vector3d> points,
                                        const SplitMergeParams& params, Bounded<Segment>& out,
                                        std::span<double> axis_values) noexcept {
  out.clear();
  Axes axes(axis_values, out.capacity());
  if (points.size() < 2) return std::unexpected(Error::empty_input);
  if (out.capacity() == 0 || !std::isfinite(params.tolerance) || !(params.tolerance > 0.0)) {
    return std::unexpected(Error::invalid_argument);
  }
  if (points.size() > 0xFFFFFFFFu) return std::unexpected(Error::capacity_exceeded);
  if (!all_finite(points)) return std::unexpected(Error::numeric_failure);

  SplitMergeStats stats;
  out.push(Segment{0, static_cast<std::uint32_t>(points.size() - 1)});
  axes.forget(0);

  // Split phase. Each step either splits segment k (at most capacity - 1 times) or moves on.
  // sibling[j]: the pair of segments j, j + 1 are the two halves of a split segment, so their
  // union is known to be beyond tolerance (pairs up to kMaxCachedPairs).
  std::array<bool, kMaxCachedPairs> sibling{};
  std::size_t k = 0;
  const std::size_t max_steps = 2 * out.capacity() + 2;
  for (std::size_t step = 0; step < max_steps && k < out.size(); ++step) {
    const Segment s = out[k];
    if (s.size() < 3) {
      axes.forget(k);
      ++k;
      continue;
    }
    // The fit is only needed when three of the points do not already rule it out.
    const Eigen::Vector3d& a = points[s.first];
    const Eigen::Vector3d& b = points[s.last];
    const std::uint32_t at = farthest_from_chord(points, s);
    const bool beyond = certainly_beyond(a, points[(s.first + s.last) / 2], b, params.tolerance) ||
                        certainly_beyond(a, points[at], b, params.tolerance);
    if (!beyond) {
      Eigen::Vector3d centroid;
      Eigen::Vector3d v;
      bool fitted = false;
      if (fit_error(points, s, centroid, v, fitted) <= params.tolerance) {
        if (fitted) {
          axes.set(k, centroid, v);
        } else {
          axes.forget(k);
        }
        ++k;
        continue;
      }
    }
    axes.forget(k);
    if (at <= s.first || at >= s.last) {
      ++k;
      continue;
    }
    if (out.full()) {
      ++stats.splits_refused;
      out.count_dropped(1);
      ++k;
      continue;
    }
    out[k] = Segment{s.first, at};
    insert_at(out, k + 1, Segment{at, s.last});
    axes.inserted(k + 1, out.size());
    ++stats.splits;
    for (std::size_t j = out.size() - 2; j > k + 1; --j) {
      if (j < kMaxCachedPairs) sibling[j] = sibling[j - 1];
    }
    if (k > 0 && k - 1 < kMaxCachedPairs) sibling[k - 1] = false;
    if (k < kMaxCachedPairs) sibling[k] = true;
    if (k + 1 < kMaxCachedPairs) sibling[k + 1] = false;
  }

  // Merge phase: merge the best-fitting adjacent pair while its union is within tolerance. The
  // fit error of each adjacent pair is kept (up to kMaxCachedPairs pairs; beyond, recomputed),
  // so a merge refits only the two new pairs around it.
  std::array<double, kMaxCachedPairs> pair_error{};
  const bool cached = out.size() <= kMaxCachedPairs + 1;
  // A pair whose ends and junction rule out a fit within tolerance can never merge: its error
  // counts as infinite without fitting it.
  const auto union_error = [&](std::size_t j) {
    if (certainly_beyond(points[out[j].first], points[out[j].last], points[out[j + 1].last],
                         params.tolerance)) {
      return std::numeric_limits<double>::infinity();
    }
    Eigen::Vector3d centroid;
    Eigen::Vector3d v;
    bool fitted = false;
    return fit_error(points, Segment{out[j].first, out[j + 1].last}, centroid, v, fitted);
  };
  if (cached) {
    for (std::size_t j = 0; j + 1 < out.size(); ++j) {
      pair_error[j] = sibling[j] ? std::numeric_limits<double>::infinity() : union_error(j);
    }
  }
  const std::size_t max_merges = out.size();
  for (std::size_t m = 0; m < max_merges && out.size() > 1; ++m) {
    std::size_t best = out.size();
    double best_error = params.tolerance;
    for (std::size_t j = 0; j + 1 < out.size(); ++j) {
      const double e = cached ? pair_error[j] : union_error(j);
      if (e <= best_error) {
        if (best == out.size() || e < best_error) {
          best = j;
          best_error = e;
        }
      }
    }
    if (best == out.size()) break;
    out[best].last = out[best + 1].last;
    axes.erased(best + 1, out.size());
    axes.forget(best);
    erase_at(out, best + 1);
    ++stats.merges;
    if (cached) {
      for (std::size_t j = best + 1; j + 1 < out.size(); ++j) pair_error[j] = pair_error[j + 1];
      if (best > 0) pair_error[best - 1] = union_error(best - 1);
      if (best + 1 < out.size()) pair_error[best] = union_error(best);
    }
  }
  return stats;
}

}  // namespace marvel::core::features
