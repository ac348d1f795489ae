// Vertical-edge extraction (thesis 2.3.4): contours to 3-D segments, selection of reliable edges.
#include "marvel/core/features/vertical_edges.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace marvel::core::features {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool positive_finite(double v) noexcept { return std::isfinite(v) && v > 0.0; }

bool params_valid(const VerticalEdgeParams& p) noexcept {
  return std::isfinite(p.max_tilt_deg) && p.max_tilt_deg >= 0.0 && p.max_tilt_deg <= 90.0 &&
         std::isfinite(p.min_length_mm) && p.min_length_mm >= 0.0 &&
         std::isfinite(p.floor_height_mm) && std::isfinite(p.ceiling_height_mm) &&
         p.ceiling_height_mm > p.floor_height_mm && positive_finite(p.line_tolerance_px) &&
         p.min_support >= 2 && p.min_fragment_support >= 2 && std::isfinite(p.min_disparity_px) &&
         p.min_disparity_px >= 0.0 && std::isfinite(p.group_max_gap_px) &&
         std::isfinite(p.group_max_overlap_px) && p.group_max_overlap_px >= 0.0 &&
         std::isfinite(p.group_tolerance_px) && p.group_tolerance_px >= 0.0 &&
         std::isfinite(p.group_disparity_tolerance_px) && p.group_disparity_tolerance_px >= 0.0 &&
         std::isfinite(p.max_image_tilt_deg) && p.max_image_tilt_deg >= 0.0 &&
         p.max_image_tilt_deg < 90.0;
}

bool params_valid(const ImageEdgeParams& p) noexcept {
  return std::isfinite(p.max_tilt_deg) && p.max_tilt_deg >= 0.0 && p.max_tilt_deg < 90.0 &&
         std::isfinite(p.min_length_px) && p.min_length_px >= 0.0 &&
         positive_finite(p.line_tolerance_px) && std::isfinite(p.min_matched_fraction) &&
         p.min_matched_fraction >= 0.0 && p.min_matched_fraction <= 1.0 &&
         std::isfinite(p.min_piece_length_px) && p.min_piece_length_px >= 0.0 &&
         std::isfinite(p.group_max_gap_px) && std::isfinite(p.group_tolerance_px) &&
         p.group_tolerance_px >= 0.0;
}

// One contour's chain in the scratch: image-plane points (alpha right, gamma up, 0) and, per
// point, its disparity (<= 0: none) and its sign code; `work` is room for one copy.
struct Chain {
  std::span<Eigen::Vector3d> points;
  std::span<double> disparity;
  std::span<double> sign;
  std::span<double> work;
};

// Splits the scratch's values into the chain's three per-point areas and the work area.
Chain chain_of(const VerticalEdgeScratch& s) noexcept {
  std::size_t cap = s.contour_points.size();
  if (s.values.size() / 3 < cap) cap = s.values.size() / 3;
  return Chain{s.contour_points.first(cap), s.values.subspan(0, cap), s.values.subspan(cap, cap),
               s.values.subspan(2 * cap, cap)};
}

double sign_code(EdgeSign s) noexcept { return static_cast<double>(static_cast<std::uint8_t>(s)); }

// The sign with more votes (ties and none: `fallback`).
EdgeSign majority(std::uint32_t pos, std::uint32_t neg, EdgeSign fallback) noexcept {
  if (pos > neg) return EdgeSign::positive;
  if (neg > pos) return EdgeSign::negative;
  return fallback;
}

// The majority sign of a piece's non-horizontal points (ties and none: `fallback`).
EdgeSign majority_sign(std::span<const double> codes, EdgeSign fallback) noexcept {
  std::uint32_t pos = 0;
  std::uint32_t neg = 0;
  for (double c : codes) {
    if (c == sign_code(EdgeSign::positive)) ++pos;
    if (c == sign_code(EdgeSign::negative)) ++neg;
  }
  return majority(pos, neg, fallback);
}

// Median of `work` (reordered). Caller: work not empty.
double median_in_place(std::span<double> work) noexcept {
  const std::size_t mid = work.size() / 2;
  std::nth_element(work.begin(), work.begin() + static_cast<std::ptrdiff_t>(mid), work.end());
  const double hi = work[mid];
  if (work.size() % 2 == 1) return hi;
  const double lo =
      *std::max_element(work.begin(), work.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lo + hi);
}

// Sensor-plane lean of an image direction (alpha, gamma) from the columns, degrees.
double image_tilt_deg(const StereoRig& rig, const Eigen::Vector3d& u) noexcept {
  const double dx = std::abs(u.x()) * rig.pixel_width_mm;
  const double dy = std::abs(u.y()) * rig.pixel_height_mm;
  return std::atan2(dx, dy) * (180.0 / kPi);
}

// Disparity-space coordinates (alpha right, gamma up, disparity) of a point on a fitted line to
// the robot frame (Eq. 2.1-2.3). Caller checks disparity > 0.
RobotPoint disparity_space_to_robot(const StereoRig& rig, const Eigen::Vector3d& q) noexcept {
  const double d_mm = rig.focal_length_mm * rig.baseline_mm / (rig.pixel_width_mm * q.z());
  return RobotPoint{
      rig.pixel_width_mm * q.x() * d_mm / rig.focal_length_mm, d_mm,
      rig.pixel_height_mm * q.y() * d_mm / rig.focal_length_mm + rig.camera_height_mm};
}

// Whether a matched edgel has a usable position and disparity (the others are skipped).
bool usable(const MatchedEdgel& e, const VerticalEdgeParams& params) noexcept {
  return std::isfinite(e.x_left_px) && std::isfinite(e.disparity_px) &&
         static_cast<double>(e.disparity_px) > params.min_disparity_px;
}

// The sign of each straight piece of one contour run: the majority of its non-horizontal
// edgels. A zero-crossing contour can turn a corner and continue along an edge of the other
// contrast (a window bar's two sides joined along a cross bar, a shelf's front and side), so
// the contour's first sign is not the sign of all its pieces. Pieces are the run's usable
// edgels [first, last] (split_and_merge's indices); a cursor walks the run once when the
// pieces come in order.
class PieceSigns {
 public:
  PieceSigns(std::span<const MatchedEdgel> run, const VerticalEdgeParams& params) noexcept
      : run_(run), params_(params) {}

  EdgeSign of(const Segment& s, EdgeSign fallback) noexcept {
    if (s.first < point_) {
      // Adjacent pieces share their breakpoint: back to the previous piece's last point.
      if (s.first == mark_point_) {
        edgel_ = mark_edgel_;
        point_ = mark_point_;
      } else {
        edgel_ = 0;
        point_ = 0;
      }
    }
    while (point_ < s.first && next() != nullptr) {
    }
    std::uint32_t pos = 0;
    std::uint32_t neg = 0;
    while (point_ <= s.last) {
      if (point_ == s.last) {
        mark_edgel_ = edgel_;
        mark_point_ = point_;
      }
      const MatchedEdgel* e = next();
      if (e == nullptr) break;
      if (e->sign == EdgeSign::positive) ++pos;
      if (e->sign == EdgeSign::negative) ++neg;
    }
    return majority(pos, neg, fallback);
  }

 private:
  // The next usable edgel (point point_, then counted), or nullptr at the end of the run.
  const MatchedEdgel* next() noexcept {
    while (edgel_ < run_.size() && !usable(run_[edgel_], params_)) ++edgel_;
    if (edgel_ == run_.size()) return nullptr;
    ++point_;
    return &run_[edgel_++];
  }

  std::span<const MatchedEdgel> run_;
  const VerticalEdgeParams& params_;
  std::size_t edgel_ = 0;    // next edgel to look at
  std::uint32_t point_ = 0;  // usable edgels passed
  // edgel_ and point_ before the last point of the latest piece was counted.
  std::size_t mark_edgel_ = 0;
  std::uint32_t mark_point_ = 0xFFFFFFFFu;
};

enum class Verdict : std::uint8_t { kept, tilt, short_edge, below_floor, ceiling, geometry };

// The ends of the least-squares line of `points`: from split_and_merge's axis when it has one
// (kAxisValues values, NaN first: none), else fitted.
bool line_ends(std::span<const Eigen::Vector3d> points, std::span<const double> axis,
               Eigen::Vector3d& a, Eigen::Vector3d& b) noexcept {
  if (axis.size() >= kAxisValues && !std::isnan(axis[0])) {
    const auto line = line_extent(points, axis);
    if (!line) return false;
    a = line->at(line->t_min);
    b = line->at(line->t_max);
    return true;
  }
  const auto line = fit_line(points);
  if (!line) return false;
  a = line->at(line->t_min);
  b = line->at(line->t_max);
  return true;
}

// The straight piece `points` (disparity space) as a fragment: its least-squares line's ends.
Verdict fragment_of(std::span<const Eigen::Vector3d> points, std::span<const double> axis,
                    const StereoRig& rig, const VerticalEdgeParams& params,
                    EdgeFragment& f) noexcept {
  Eigen::Vector3d a;
  Eigen::Vector3d b;
  if (!line_ends(points, axis, a, b)) return Verdict::geometry;
  if (!(a.z() > params.min_disparity_px) || !(b.z() > params.min_disparity_px)) {
    return Verdict::geometry;
  }
  if (image_tilt_deg(rig, b - a) > params.max_image_tilt_deg) return Verdict::tilt;
  f.low = a.y() <= b.y() ? a : b;
  f.high = a.y() <= b.y() ? b : a;
  f.support = static_cast<std::uint32_t>(points.size());
  f.covered_px = f.high.y() - f.low.y();
  f.alive = true;
  return Verdict::kept;
}

// Judges the 3-D segment between two disparity-space ends; fills `edge` when kept.
// `covered` is the share of the segment its pieces cover (1 for one piece).
Verdict judge_ends(const Eigen::Vector3d& a, const Eigen::Vector3d& b, std::uint32_t support,
                   double covered, const StereoRig& rig, const VerticalEdgeParams& params,
                   VerticalEdge& edge) noexcept {
  if (!(a.z() > params.min_disparity_px) || !(b.z() > params.min_disparity_px)) {
    return Verdict::geometry;
  }
  RobotPoint p = disparity_space_to_robot(rig, a);
  RobotPoint q = disparity_space_to_robot(rig, b);
  if (q.z_mm < p.z_mm) {
    const RobotPoint t = p;
    p = q;
    q = t;
  }
  const double dx = q.x_mm - p.x_mm;
  const double dy = q.y_mm - p.y_mm;
  const double dz = q.z_mm - p.z_mm;
  const double length = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (!std::isfinite(length)) return Verdict::geometry;
  const double tilt_deg =
      length > 0.0 ? std::acos(dz / length < 1.0 ? dz / length : 1.0) * (180.0 / kPi) : 90.0;
  if (tilt_deg > params.max_tilt_deg) return Verdict::tilt;
  if (!(length * covered > params.min_length_mm)) return Verdict::short_edge;
  const RobotPoint mid{(p.x_mm + q.x_mm) / 2.0, (p.y_mm + q.y_mm) / 2.0, (p.z_mm + q.z_mm) / 2.0};
  if (mid.z_mm < params.floor_height_mm) return Verdict::below_floor;
  if (mid.z_mm >= params.ceiling_height_mm) return Verdict::ceiling;
  const auto m = project(rig, mid);
  if (!m) return Verdict::geometry;
  const auto bounds = uncertainty(rig, *m, params.geometry);
  if (!bounds) return Verdict::geometry;
  edge.bottom = p;
  edge.top = q;
  edge.midpoint = mid;
  edge.uncertainty = *bounds;
  edge.midpoint_disparity_px = m->disparity_px;
  edge.left_column_px = m->x_left_px;
  edge.length_mm = length;
  edge.tilt_deg = tilt_deg;
  edge.support = support;
  return Verdict::kept;
}

// How pieces are grouped (VerticalEdgeParams, ImageEdgeParams).
struct GroupParams {
  double max_gap_px = 0.0;
  double max_overlap_px = 0.0;
  double tolerance_px = 0.0;
  double disparity_tolerance_px = 0.0;
};

// Whether `e` lies on the line through l.low and l.high (extended), column and disparity.
bool on_line(const EdgeFragment& l, const Eigen::Vector3d& e, const GroupParams& params) noexcept {
  const double span = l.high.y() - l.low.y();
  if (!(span > 0.0)) return false;
  const double t = (e.y() - l.low.y()) / span;
  const Eigen::Vector3d at = l.low + t * (l.high - l.low);
  return std::abs(e.x() - at.x()) <= params.tolerance_px &&
         std::abs(e.z() - at.z()) <= params.disparity_tolerance_px;
}

bool can_group(const EdgeFragment& a, const EdgeFragment& b, const GroupParams& params) noexcept {
  if (a.sign != b.sign) return false;
  const double gap_ab = b.low.y() - a.high.y();  // b above a
  const double gap_ba = a.low.y() - b.high.y();  // a above b
  const double gap = gap_ab > gap_ba ? gap_ab : gap_ba;
  if (gap > params.max_gap_px || gap < -params.max_overlap_px) return false;
  const bool a_longer = (a.high.y() - a.low.y()) >= (b.high.y() - b.low.y());
  const EdgeFragment& l = a_longer ? a : b;
  const EdgeFragment& s = a_longer ? b : a;
  return on_line(l, s.low, params) && on_line(l, s.high, params);
}

// Fragment `a` takes in `b` (which dies).
void absorb(EdgeFragment& a, EdgeFragment& b) noexcept {
  if (b.low.y() < a.low.y()) a.low = b.low;
  if (b.high.y() > a.high.y()) a.high = b.high;
  a.support += b.support;
  a.covered_px += b.covered_px;
  const double w = a.disparity_support + b.disparity_support;
  if (w > 0.0) {
    a.disparity_px =
        (a.disparity_px * a.disparity_support + b.disparity_px * b.disparity_support) / w;
  }
  a.disparity_support = w;
  b.alive = false;
}

// Greedy grouping: each live fragment absorbs every later collinear one, repeating while it
// grows. Each absorption removes a fragment, so the work is O(n^2) comparisons.
std::uint32_t group_fragments_plain(std::span<EdgeFragment> f, const GroupParams& params) noexcept {
  std::uint32_t grouped = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!f[i].alive) continue;
    bool grew = true;
    while (grew) {
      grew = false;
      for (std::size_t j = i + 1; j < f.size(); ++j) {
        if (!f[j].alive || !can_group(f[i], f[j], params)) continue;
        absorb(f[i], f[j]);
        ++grouped;
        grew = true;
      }
    }
  }
  return grouped;
}

// Fragments whose indices a grouping list holds (on the stack).
constexpr std::size_t kMaxListedFragments = 1024;

// group_fragments_plain, the same absorptions in the same order: only fragments of one sign can
// group, so each sign's fragments are grouped apart, in index order, and each pass over the
// later fragments drops the ones it absorbs from the list (no dead fragment is looked at again).
std::uint32_t group_fragments(std::span<EdgeFragment> f, const GroupParams& params) noexcept {
  if (f.size() > kMaxListedFragments) return group_fragments_plain(f, params);
  std::array<std::uint16_t, kMaxListedFragments> list{};
  std::uint32_t grouped = 0;
  for (const EdgeSign sign : {EdgeSign::positive, EdgeSign::negative, EdgeSign::horizontal}) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (f[i].alive && f[i].sign == sign) list[n++] = static_cast<std::uint16_t>(i);
    }
    for (std::size_t a = 0; a < n; ++a) {
      EdgeFragment& fi = f[list[a]];
      bool grew = true;
      while (grew) {
        grew = false;
        std::size_t kept = a + 1;
        for (std::size_t b = a + 1; b < n; ++b) {
          EdgeFragment& fj = f[list[b]];
          if (can_group(fi, fj, params)) {
            absorb(fi, fj);
            ++grouped;
            grew = true;
          } else {
            list[kept++] = list[b];
          }
        }
        n = kept;
      }
    }
  }
  return grouped;
}

void count(Verdict v, VerticalEdgeStats& stats) noexcept {
  switch (v) {
    case Verdict::kept: ++stats.edges; break;
    case Verdict::tilt: ++stats.rejected_tilt; break;
    case Verdict::short_edge: ++stats.rejected_short; break;
    case Verdict::below_floor: ++stats.rejected_below_floor; break;
    case Verdict::ceiling: ++stats.rejected_ceiling; break;
    case Verdict::geometry: ++stats.rejected_geometry; break;
  }
}

// Judges a fragment and appends it to `out` when kept.
void emit(const EdgeFragment& f, const StereoRig& rig, const VerticalEdgeParams& params,
          VerticalEdgeStats& stats, Bounded<VerticalEdge>& out) noexcept {
  if (f.support < params.min_support) {
    ++stats.rejected_few_edgels;
    return;
  }
  VerticalEdge edge;
  const double extent = f.high.y() - f.low.y();
  const double covered = extent > 0.0 && f.covered_px < extent ? f.covered_px / extent : 1.0;
  const Verdict v = judge_ends(f.low, f.high, f.support, covered, rig, params, edge);
  count(v, stats);
  if (v != Verdict::kept) return;
  edge.contour = f.contour;
  edge.sign = f.sign;
  out.push(edge);
}

}  // namespace

std::uint32_t detail::group_collinear_fragments(std::span<EdgeFragment> fragments,
                                                double max_gap_px, double max_overlap_px,
                                                double tolerance_px, double disparity_tolerance_px,
                                                bool plain) noexcept {
  const GroupParams params{max_gap_px, max_overlap_px, tolerance_px, disparity_tolerance_px};
  return plain ? group_fragments_plain(fragments, params) : group_fragments(fragments, params);
}

Result<VerticalEdgeStats> extract_vertical_edges(std::span<const MatchedEdgel> edgels,
                                                 const StereoRig& rig,
                                                 const VerticalEdgeParams& params,
                                                 VerticalEdgeScratch scratch,
                                                 Bounded<VerticalEdge>& out) noexcept {
  if (!rig_is_valid(rig) || !params_valid(params) || scratch.contour_points.empty() ||
      scratch.segments.empty()) {
    return std::unexpected(Error::invalid_argument);
  }
  VerticalEdgeStats stats;
  const double cx = rig.left_centre.x_px;
  const double cy = rig.left_centre.y_px;
  Bounded<EdgeFragment> fragments(scratch.fragments);
  const bool grouping = params.group_collinear && !scratch.fragments.empty();
  const std::uint32_t min_piece = grouping ? params.min_fragment_support : params.min_support;
  // The scratch's per-point values are free here: they keep split-and-merge's fitted axes, so
  // the pieces are not fitted twice (too small a scratch: every piece is refitted).
  const std::span<double> axes = scratch.values.size() >= kAxisValues * scratch.segments.size()
                                     ? scratch.values.first(kAxisValues * scratch.segments.size())
                                     : std::span<double>{};
  std::size_t begin = 0;
  // Each pass consumes one contour run (at least one edgel), so edgels.size() passes suffice.
  while (begin < edgels.size()) {
    const std::uint32_t contour = edgels[begin].contour;
    std::size_t end = begin;
    while (end < edgels.size() && edgels[end].contour == contour) ++end;
    ++stats.contours;

    std::size_t n = 0;
    EdgeSign sign = edgels[begin].sign;
    bool have_sign = false;
    const std::size_t run_begin = begin;
    for (std::size_t i = begin; i < end; ++i) {
      const MatchedEdgel& e = edgels[i];
      if (!usable(e, params)) {
        ++stats.edgels_invalid;
        continue;
      }
      if (n == scratch.contour_points.size()) {
        ++stats.edgels_dropped;
        continue;
      }
      if (!have_sign && e.sign != EdgeSign::horizontal) {
        sign = e.sign;
        have_sign = true;
      }
      scratch.contour_points[n++] =
          Eigen::Vector3d(static_cast<double>(e.x_left_px) - cx, cy - static_cast<double>(e.y_px),
                          static_cast<double>(e.disparity_px));
    }
    begin = end;
    if (n < min_piece) {
      if (n > 0) ++stats.rejected_few_edgels;
      continue;
    }

    const std::span<const Eigen::Vector3d> points(scratch.contour_points.data(), n);
    Bounded<Segment> segments(scratch.segments);
    const auto sm =
        split_and_merge(points, SplitMergeParams{params.line_tolerance_px}, segments, axes);
    if (!sm) {
      ++stats.rejected_geometry;
      continue;
    }
    stats.segments_refused += sm->splits_refused;
    PieceSigns signs{edgels.subspan(run_begin, end - run_begin), params};
    for (std::size_t k = 0; k < segments.size(); ++k) {
      const Segment& s = segments[k];
      ++stats.segments;
      if (s.size() < min_piece) {
        ++stats.rejected_few_edgels;
        continue;
      }
      EdgeFragment f;
      const std::span<const double> axis =
          axes.empty() ? std::span<const double>{} : axes.subspan(kAxisValues * k, kAxisValues);
      const Verdict v = fragment_of(points.subspan(s.first, s.size()), axis, rig, params, f);
      if (v != Verdict::kept) {
        count(v, stats);
        continue;
      }
      f.contour = contour;
      f.sign = params.sign_per_piece ? signs.of(s, sign) : sign;
      if (!grouping) {
        emit(f, rig, params, stats, out);
      } else if (!fragments.push(f)) {
        ++stats.fragments_dropped;
        emit(f, rig, params, stats, out);
      }
    }
  }
  stats.grouped =
      group_fragments(fragments.items(),
                      GroupParams{params.group_max_gap_px, params.group_max_overlap_px,
                                  params.group_tolerance_px, params.group_disparity_tolerance_px});
  for (const EdgeFragment& f : fragments.items()) {
    if (f.alive) emit(f, rig, params, stats, out);
  }
  return stats;
}

Result<ImageEdgeStats> extract_image_edges(std::span<const EdgePoint> points,
                                           std::span<const stereo::EdgeContour> contours,
                                           std::span<const float> disparities, const StereoRig& rig,
                                           const ImageEdgeParams& params,
                                           VerticalEdgeScratch scratch,
                                           Bounded<ImageEdge>& out) noexcept {
  const Chain chain = chain_of(scratch);
  if (!rig_is_valid(rig) || !params_valid(params) || chain.points.empty() ||
      scratch.segments.empty() || (!disparities.empty() && disparities.size() != points.size())) {
    return std::unexpected(Error::invalid_argument);
  }
  ImageEdgeStats stats;
  const double cx = rig.left_centre.x_px;
  const double cy = rig.left_centre.y_px;
  // Fewest rows a piece of min_length_px within max_tilt_deg spans (less 1 px for the fit; its
  // lean in pixels is at most its lean on the sensor when pixels are wider than high, and the
  // bound is loose enough for the thesis rig's 3% aspect either way).
  const bool grouping = params.group_collinear && !scratch.fragments.empty();
  const double min_piece = grouping ? params.min_piece_length_px : params.min_length_px;
  const double min_rows = min_piece * std::cos(params.max_tilt_deg * (kPi / 180.0)) * 0.97 - 1.0;
  Bounded<EdgeFragment> fragments(scratch.fragments);
  // Judges a piece or group (ends in the image plane) and appends it when kept.
  const auto emit_image = [&](const EdgeFragment& f) {
    const double extent = f.high.y() - f.low.y();
    const double covered = f.covered_px < extent ? f.covered_px : extent;
    const Eigen::Vector3d u = f.high - f.low;
    if (covered * std::sqrt(1.0 + (u.x() * u.x()) / (u.y() * u.y())) < params.min_length_px) {
      ++stats.rejected_short;
      return;
    }
    ImageEdge edge;
    // The line's crossing of gamma = 0 (the horizon row cy).
    edge.column_px = cx + f.low.x() - f.low.y() * u.x() / u.y();
    edge.length_px = u.norm();
    edge.sign = f.sign;
    if (f.disparity_support > 0.0) {
      edge.disparity_px = f.disparity_px;
      ++stats.with_disparity;
    }
    ++stats.edges;
    out.push(edge);
  };
  for (const stereo::EdgeContour& c : contours) {
    ++stats.contours;
    if (c.first > points.size() || c.count > points.size() - c.first) {
      stats.points_invalid += c.count;
      continue;
    }
    // A contour spanning fewer rows than the shortest acceptable piece has none.
    std::int32_t y_min = 0;
    std::int32_t y_max = -1;
    for (std::uint32_t k = c.first; k < c.first + c.count; ++k) {
      const std::int32_t y = points[k].y_px;
      if (k == c.first || y < y_min) y_min = y;
      if (k == c.first || y > y_max) y_max = y;
    }
    if (static_cast<double>(y_max - y_min) + 1.0 < min_rows) {
      ++stats.rejected_short;  // the whole contour, without splitting it
      continue;
    }
    std::size_t n = 0;
    for (std::uint32_t k = c.first; k < c.first + c.count; ++k) {
      const EdgePoint& e = points[k];
      if (!std::isfinite(e.x_px)) {
        ++stats.points_invalid;
        continue;
      }
      if (n == chain.points.size()) {
        ++stats.points_dropped;
        continue;
      }
      chain.points[n] =
          Eigen::Vector3d(static_cast<double>(e.x_px) - cx, cy - static_cast<double>(e.y_px), 0.0);
      const double d = disparities.empty() ? 0.0 : static_cast<double>(disparities[k]);
      chain.disparity[n] = std::isfinite(d) && d > 0.0 ? d : 0.0;
      chain.sign[n] = sign_code(e.sign);
      ++n;
    }
    if (n < 2) continue;
    const std::span<const Eigen::Vector3d> pts(chain.points.data(), n);
    Bounded<Segment> segments(scratch.segments);
    const auto sm = split_and_merge(pts, SplitMergeParams{params.line_tolerance_px}, segments);
    if (!sm) continue;
    stats.segments_refused += sm->splits_refused;
    for (const Segment& s : segments.items()) {
      ++stats.segments;
      const auto line = fit_line(pts.subspan(s.first, s.size()));
      if (!line) continue;
      const double length = line->t_max - line->t_min;
      if (length < min_piece) {
        ++stats.rejected_short;
        continue;
      }
      const Eigen::Vector3d& u = line->direction;
      if (image_tilt_deg(rig, u) > params.max_tilt_deg || u.y() == 0.0) {
        ++stats.rejected_tilt;
        continue;
      }
      EdgeFragment f;
      const Eigen::Vector3d a = line->at(line->t_min);
      const Eigen::Vector3d b = line->at(line->t_max);
      f.low = a.y() <= b.y() ? a : b;
      f.high = a.y() <= b.y() ? b : a;
      f.covered_px = f.high.y() - f.low.y();
      f.support = s.size();
      f.sign = majority_sign(std::span<const double>(chain.sign).subspan(s.first, s.size()),
                             EdgeSign::positive);
      std::size_t matched = 0;
      for (std::uint32_t i = s.first; i <= s.last; ++i) {
        if (chain.disparity[i] > 0.0) chain.work[matched++] = chain.disparity[i];
      }
      if (matched > 0 && static_cast<double>(matched) >=
                             params.min_matched_fraction * static_cast<double>(s.size())) {
        f.disparity_px = median_in_place(chain.work.first(matched));
        f.disparity_support = static_cast<double>(matched);
      }
      if (!grouping) {
        emit_image(f);
      } else if (!fragments.push(f)) {
        ++stats.fragments_dropped;
        emit_image(f);
      }
    }
  }
  // Image pieces carry no disparity in z (0), so only columns and rows decide the grouping.
  stats.grouped = group_fragments(
      fragments.items(), GroupParams{params.group_max_gap_px, 0.0, params.group_tolerance_px, 1.0});
  for (const EdgeFragment& f : fragments.items()) {
    if (f.alive) emit_image(f);
  }
  return stats;
}

}  // namespace marvel::core::features
