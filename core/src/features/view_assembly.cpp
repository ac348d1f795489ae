// 360-degree view assembly (thesis 2.3.5): view rotation and interval matching between views.
#include "marvel/core/features/view_assembly.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace marvel::core::features {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kMaxIndex16 = 0xFFFF;

bool finite(double v) noexcept { return std::isfinite(v); }

bool params_valid(const IntervalMatchParams& p) noexcept {
  return finite(p.odometry_tolerance_deg) && p.odometry_tolerance_deg >= 0.0 &&
         p.odometry_tolerance_deg < 90.0 && finite(p.interval_sigma_deg) &&
         p.interval_sigma_deg > 0.0 && finite(p.max_interval_mismatch_deg) &&
         p.max_interval_mismatch_deg >= 0.0 && finite(p.skip_penalty) && p.skip_penalty >= 0.0 &&
         finite(p.length_weight) && p.length_weight >= 0.0 && finite(p.max_disparity_mismatch_px) &&
         p.max_disparity_mismatch_px >= 0.0 && p.min_matched_edges >= 1;
}

// Converts, counts and sorts (stable insertion sort, bounded by the scratch size squared).
std::size_t load_bearings(std::span<const ImageEdge> edges, const StereoRig& rig,
                          std::span<SignedBearing> out, ViewRotation& r) noexcept {
  const std::size_t cap = out.size() < kMaxIndex16 ? out.size() : kMaxIndex16;
  std::size_t n = 0;
  for (const ImageEdge& e : edges) {
    if (!finite(e.column_px)) {
      ++r.edges_invalid;
      continue;
    }
    if (n == cap) {
      ++r.edges_dropped;
      continue;
    }
    out[n++] = SignedBearing{column_bearing_deg(rig, e.column_px),
                             finite(e.length_px) && e.length_px > 0.0 ? e.length_px : 0.0,
                             finite(e.disparity_px) && e.disparity_px > 0.0 ? e.disparity_px : 0.0,
                             e.sign};
  }
  for (std::size_t i = 1; i < n; ++i) {
    const SignedBearing v = out[i];
    std::size_t j = i;
    while (j > 0 && out[j - 1].bearing_deg > v.bearing_deg) {
      out[j] = out[j - 1];
      --j;
    }
    out[j] = v;
  }
  return n;
}

bool compatible(const SignedBearing& a, const SignedBearing& b, double odometry_deg,
                const IntervalMatchParams& p) noexcept {
  if (p.match_signs && a.sign != b.sign) return false;
  const double offset = b.bearing_deg - a.bearing_deg;
  if (!(std::abs(offset - odometry_deg) <= p.odometry_tolerance_deg)) return false;
  if (p.max_disparity_mismatch_px > 0.0 && a.disparity_px > 0.0 && b.disparity_px > 0.0) {
    // Depth along the optical axis is r cos(bearing); disparity is inversely proportional.
    const double expected = a.disparity_px * std::cos(a.bearing_deg * (kPi / 180.0)) /
                            std::cos(b.bearing_deg * (kPi / 180.0));
    if (std::abs(b.disparity_px - expected) > p.max_disparity_mismatch_px) return false;
  }
  return true;
}

// Attribute cost of pairing a with b: the mismatch of their image lengths.
double pair_cost(const SignedBearing& a, const SignedBearing& b,
                 const IntervalMatchParams& p) noexcept {
  if (!(a.length_px > 0.0) || !(b.length_px > 0.0)) return 0.0;
  return p.length_weight * std::abs(std::log(a.length_px / b.length_px));
}

// The r-th smallest value (0-based) of value(offset) over the chain ending at `end`. O(n^2)
// over the chain (at most min(previous, current) pairs long), no storage.
template <class Value>
double chain_order_statistic(std::span<const IntervalCandidate> c, std::int32_t end, std::size_t r,
                             Value value) noexcept {
  for (std::int32_t k = end; k >= 0; k = c[static_cast<std::size_t>(k)].predecessor) {
    const double v = value(c[static_cast<std::size_t>(k)].offset_deg);
    std::size_t less = 0;
    std::size_t equal = 0;
    for (std::int32_t q = end; q >= 0; q = c[static_cast<std::size_t>(q)].predecessor) {
      const double w = value(c[static_cast<std::size_t>(q)].offset_deg);
      if (w < v) ++less;
      if (w == v) ++equal;
    }
    if (less <= r && r < less + equal) return v;
  }
  return value(c[static_cast<std::size_t>(end)].offset_deg);  // not reached for a valid chain
}

template <class Value>
double chain_median(std::span<const IntervalCandidate> c, std::int32_t end, std::size_t length,
                    Value value) noexcept {
  if (length % 2 == 1) return chain_order_statistic(c, end, length / 2, value);
  return 0.5 * (chain_order_statistic(c, end, length / 2 - 1, value) +
                chain_order_statistic(c, end, length / 2, value));
}

bool profile_params_valid(const ProfileParams& p) noexcept {
  const std::uint32_t signs = p.separate_signs ? 2u : 1u;
  return finite(p.bin_deg) && p.bin_deg > 0.0 && finite(p.spread_deg) &&
         p.spread_deg >= p.bin_deg && p.spread_deg <= 64.0 * p.bin_deg && p.elevation_bands >= 1 &&
         p.elevation_bands <= ViewProfile::kMaxChannels / signs && finite(p.min_overlap_points) &&
         p.min_overlap_points >= 0.0 && finite(p.min_correlation) && p.min_correlation <= 1.0 &&
         finite(p.max_runner_up_ratio) && p.max_runner_up_ratio >= 0.0 &&
         finite(p.peak_separation_deg) && p.peak_separation_deg >= 0.0;
}

// Azimuth bins and elevation bands of the profile of a rig's left image.
struct ProfileLayout {
  std::uint32_t bins = 0;  // ViewProfile::kMaxBins + 1 when the rig needs more
  std::uint32_t channels = 0;
  double first_bearing_deg = 0.0;
  double bottom_elevation_deg = 0.0;
  double band_deg = 0.0;
};

// Caller: rig and params valid.
ProfileLayout profile_layout(const StereoRig& rig, const ProfileParams& params) noexcept {
  ProfileLayout l;
  const double width = static_cast<double>(rig.image.width);
  const double height = static_cast<double>(rig.image.height);
  const double cy = rig.left_centre.y_px;
  const double f = rig.focal_length_mm;
  l.first_bearing_deg = column_bearing_deg(rig, -0.5) - params.spread_deg;
  const double last = column_bearing_deg(rig, width - 0.5) + params.spread_deg;
  const double bins = std::ceil((last - l.first_bearing_deg) / params.bin_deg) + 1.0;
  l.bins = bins <= static_cast<double>(ViewProfile::kMaxBins)
               ? static_cast<std::uint32_t>(bins)
               : static_cast<std::uint32_t>(ViewProfile::kMaxBins + 1);
  l.channels = params.elevation_bands * (params.separate_signs ? 2u : 1u);
  // Elevations of the image's top and bottom edges on the optical axis (the extremes).
  const double top = std::atan2((cy + 0.5) * rig.pixel_height_mm, f) * (180.0 / kPi);
  l.bottom_elevation_deg = std::atan2((cy - height + 0.5) * rig.pixel_height_mm, f) * (180.0 / kPi);
  l.band_deg = (top - l.bottom_elevation_deg) / static_cast<double>(params.elevation_bands);
  return l;
}

// The profile match's outcome: the rotation and its figures, and why it is refused (ok: none).
struct ProfileMatch {
  ViewRotation rotation;
  bool ok = false;
  Error why = Error::not_found;
};

// Normalised (zero-mean) correlation of the two profiles over their overlap when `current` is
// shifted by `shift` bins (previous bin k against current bin k + shift); also the crossings of
// each in the overlap. Caller: |shift| < bins.
double profile_correlation(const ViewProfile& previous, const ViewProfile& current,
                           std::int32_t shift, double& previous_points,
                           double& current_points) noexcept {
  const std::int32_t bins = static_cast<std::int32_t>(previous.bins);
  const std::int32_t k0 = shift < 0 ? -shift : 0;
  const std::int32_t k1 = shift > 0 ? bins - shift : bins;
  const double n = static_cast<double>(k1 - k0);
  double cov = 0.0;
  double var_p = 0.0;
  double var_c = 0.0;
  previous_points = 0.0;
  current_points = 0.0;
  for (std::size_t ch = 0; ch < previous.channels; ++ch) {
    const float* p = previous.weight.data() + ch * ViewProfile::kMaxBins;
    const float* c = current.weight.data() + ch * ViewProfile::kMaxBins;
    double sp = 0.0;
    double sc = 0.0;
    double spp = 0.0;
    double scc = 0.0;
    double spc = 0.0;
    for (std::int32_t k = k0; k < k1; ++k) {
      const double a = static_cast<double>(p[k]);
      const double b = static_cast<double>(c[k + shift]);
      sp += a;
      sc += b;
      spp += a * a;
      scc += b * b;
      spc += a * b;
    }
    cov += spc - sp * sc / n;
    var_p += spp - sp * sp / n;
    var_c += scc - sc * sc / n;
    previous_points += sp;
    current_points += sc;
  }
  if (!(var_p > 0.0) || !(var_c > 0.0)) return 0.0;
  return cov / std::sqrt(var_p * var_c);
}

bool profile_valid(const ViewProfile& p) noexcept {
  return p.bins > 0 && p.bins <= ViewProfile::kMaxBins && p.channels > 0 &&
         p.channels <= ViewProfile::kMaxChannels && finite(p.bin_deg) && p.bin_deg > 0.0 &&
         finite(p.first_bearing_deg);
}

// Checks the inputs (invalid_argument: parameters, odometry, profiles of different layouts),
// then matches.
ProfileMatch profile_match(const ViewProfile& previous, const ViewProfile& current,
                           double odometry_deg, const IntervalMatchParams& params) noexcept {
  ProfileMatch m;
  m.rotation.source = RotationSource::profiles;
  if (!params_valid(params) || !profile_params_valid(params.profile) || !finite(odometry_deg) ||
      !profile_valid(previous) || !profile_valid(current) || previous.bins != current.bins ||
      previous.channels != current.channels ||
      previous.first_bearing_deg != current.first_bearing_deg ||
      previous.bin_deg != current.bin_deg) {
    m.why = Error::invalid_argument;
    return m;
  }
  const ProfileParams& pp = params.profile;
  const double bin = previous.bin_deg;
  const std::int32_t bins = static_cast<std::int32_t>(previous.bins);
  std::int32_t lo =
      static_cast<std::int32_t>(std::ceil((odometry_deg - params.odometry_tolerance_deg) / bin));
  std::int32_t hi =
      static_cast<std::int32_t>(std::floor((odometry_deg + params.odometry_tolerance_deg) / bin));
  if (lo < 1 - bins) lo = 1 - bins;
  if (hi > bins - 1) hi = bins - 1;
  if (hi - lo < 2) return m;  // no interior shift: the views do not overlap
  std::array<double, 2 * ViewProfile::kMaxBins> scores{};
  std::size_t best = 0;
  for (std::int32_t s = lo; s <= hi; ++s) {
    double pp_points = 0.0;
    double pc_points = 0.0;
    const std::size_t i = static_cast<std::size_t>(s - lo);
    scores[i] = profile_correlation(previous, current, s, pp_points, pc_points);
    if (scores[i] > scores[best]) best = i;
  }
  const std::size_t count = static_cast<std::size_t>(hi - lo + 1);
  // The best shift's figures, and the best local maximum at least peak_separation_deg away
  // (window ends count when they rise towards the end).
  double previous_points = 0.0;
  double current_points = 0.0;
  const double peak = profile_correlation(previous, current, lo + static_cast<std::int32_t>(best),
                                          previous_points, current_points);
  const double separation_bins = pp.peak_separation_deg / bin;
  double runner_up = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const double d = i > best ? static_cast<double>(i - best) : static_cast<double>(best - i);
    if (d < separation_bins) continue;
    const bool left_ok = i == 0 || scores[i] >= scores[i - 1];
    const bool right_ok = i + 1 == count || scores[i] >= scores[i + 1];
    if (left_ok && right_ok && scores[i] > runner_up) runner_up = scores[i];
  }
  m.rotation.profile_correlation = peak;
  m.rotation.profile_runner_up = runner_up;
  m.rotation.overlap_points = previous_points < current_points ? previous_points : current_points;
  m.rotation.candidates = static_cast<std::uint32_t>(count);
  if (best == 0 || best + 1 == count) return m;  // the peak is outside the window
  if (!(m.rotation.overlap_points >= pp.min_overlap_points) || !(peak >= pp.min_correlation) ||
      !(peak > 0.0) || !(runner_up < pp.max_runner_up_ratio * peak)) {
    return m;
  }
  // Parabola through the peak and its neighbours.
  const double l = scores[best - 1];
  const double c = scores[best];
  const double r = scores[best + 1];
  const double curvature = l - 2.0 * c + r;
  const double delta = curvature < 0.0 ? 0.5 * (l - r) / curvature : 0.0;
  m.rotation.rotation_deg =
      (static_cast<double>(lo + static_cast<std::int32_t>(best)) + delta) * bin;
  m.rotation.confidence = peak < 1.0 ? peak : 1.0;
  m.ok = true;
  return m;
}

ViewRotation odometry_rotation(double odometry_rotation_deg, Error why) noexcept {
  ViewRotation fallback;
  fallback.rotation_deg = finite(odometry_rotation_deg) ? odometry_rotation_deg : 0.0;
  fallback.measured = false;
  fallback.source = RotationSource::odometry;
  fallback.why = why;
  return fallback;
}

}  // namespace

RobotPoint rotate_about_z(const RobotPoint& p, double heading_deg) noexcept {
  const double a = heading_deg * (kPi / 180.0);
  const double c = std::cos(a);
  const double s = std::sin(a);
  return RobotPoint{c * p.x_mm - s * p.y_mm, s * p.x_mm + c * p.y_mm, p.z_mm};
}

VerticalEdge rotate_edge(const VerticalEdge& edge, double heading_deg) noexcept {
  VerticalEdge r = edge;
  r.bottom = rotate_about_z(edge.bottom, heading_deg);
  r.top = rotate_about_z(edge.top, heading_deg);
  r.midpoint = rotate_about_z(edge.midpoint, heading_deg);
  const PointBounds& b = edge.uncertainty;
  for (int corner = 0; corner < 4; ++corner) {
    const RobotPoint q =
        rotate_about_z(RobotPoint{(corner & 1) != 0 ? b.max.x_mm : b.min.x_mm,
                                  (corner & 2) != 0 ? b.max.y_mm : b.min.y_mm, b.min.z_mm},
                       heading_deg);
    if (corner == 0 || q.x_mm < r.uncertainty.min.x_mm) r.uncertainty.min.x_mm = q.x_mm;
    if (corner == 0 || q.y_mm < r.uncertainty.min.y_mm) r.uncertainty.min.y_mm = q.y_mm;
    if (corner == 0 || q.x_mm > r.uncertainty.max.x_mm) r.uncertainty.max.x_mm = q.x_mm;
    if (corner == 0 || q.y_mm > r.uncertainty.max.y_mm) r.uncertainty.max.y_mm = q.y_mm;
  }
  return r;
}

Result<std::uint32_t> add_view_to_data_set(std::span<const VerticalEdge> view_edges,
                                           double heading_deg, std::uint16_t view,
                                           Bounded<VerticalEdge>& out) noexcept {
  if (!finite(heading_deg)) return std::unexpected(Error::invalid_argument);
  std::uint32_t kept = 0;
  for (const VerticalEdge& e : view_edges) {
    VerticalEdge r = rotate_edge(e, heading_deg);
    r.view = view;
    if (out.push(r)) ++kept;
  }
  return kept;
}

Result<ViewRotation> measure_view_rotation(std::span<const ImageEdge> previous,
                                           std::span<const ImageEdge> current, const StereoRig& rig,
                                           double odometry_rotation_deg,
                                           const IntervalMatchParams& params,
                                           IntervalMatchScratch scratch) noexcept {
  if (!rig_is_valid(rig) || !params_valid(params) || !finite(odometry_rotation_deg) ||
      scratch.previous.empty() || scratch.current.empty() || scratch.candidates.empty()) {
    return std::unexpected(Error::invalid_argument);
  }
  ViewRotation r;
  const std::size_t m = load_bearings(previous, rig, scratch.previous, r);
  const std::size_t n = load_bearings(current, rig, scratch.current, r);
  const std::span<const SignedBearing> a = scratch.previous.first(m);
  const std::span<const SignedBearing> b = scratch.current.first(n);

  // Candidate pairings in (previous, current) order; count the overlap on both sides.
  std::size_t n_cand = 0;
  std::uint32_t prev_overlap = 0;
  for (std::size_t i = 0; i < m; ++i) {
    bool any = false;
    for (std::size_t j = 0; j < n; ++j) {
      if (!compatible(a[i], b[j], odometry_rotation_deg, params)) continue;
      any = true;
      if (n_cand == scratch.candidates.size()) {
        ++r.candidates_dropped;
        continue;
      }
      scratch.candidates[n_cand++] = IntervalCandidate{static_cast<std::uint16_t>(i),
                                                       static_cast<std::uint16_t>(j),
                                                       b[j].bearing_deg - a[i].bearing_deg,
                                                       pair_cost(a[i], b[j], params),
                                                       0.0,
                                                       -1};
    }
    if (any) ++prev_overlap;
  }
  std::uint32_t cur_overlap = 0;
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t i = 0; i < m; ++i) {
      if (compatible(a[i], b[j], odometry_rotation_deg, params)) {
        ++cur_overlap;
        break;
      }
    }
  }
  r.overlap_edges = prev_overlap < cur_overlap ? prev_overlap : cur_overlap;
  r.candidates = static_cast<std::uint32_t>(n_cand);
  if (n_cand == 0) return std::unexpected(Error::not_found);

  // Dynamic programme over order-preserving chains of pairings (Ohta-Kanade-like): each pair
  // scores 1; joining it to an earlier pair costs the squared interval mismatch and the skipped
  // edges in between.
  const std::span<IntervalCandidate> c = scratch.candidates.first(n_cand);
  const double inv_sigma = 1.0 / params.interval_sigma_deg;
  std::int32_t best_end = 0;
  for (std::size_t s = 0; s < n_cand; ++s) {
    IntervalCandidate& cs = c[s];
    cs.score = 1.0 - cs.cost;
    cs.predecessor = -1;
    for (std::size_t p = 0; p < s; ++p) {
      const IntervalCandidate& cp = c[p];
      if (cp.previous >= cs.previous || cp.current >= cs.current) continue;
      const double e = cp.offset_deg - cs.offset_deg;
      if (std::abs(e) > params.max_interval_mismatch_deg) continue;
      const double skipped = static_cast<double>(cs.previous - cp.previous - 1) +
                             static_cast<double>(cs.current - cp.current - 1);
      const double score = cp.score + 1.0 - cs.cost - (e * inv_sigma) * (e * inv_sigma) -
                           params.skip_penalty * skipped;
      if (score > cs.score) {
        cs.score = score;
        cs.predecessor = static_cast<std::int32_t>(p);
      }
    }
    if (cs.score > c[static_cast<std::size_t>(best_end)].score) {
      best_end = static_cast<std::int32_t>(s);
    }
  }

  // Robust estimate over the chain: median, then the mean of the pairs near it.
  std::size_t length = 0;
  for (std::int32_t k = best_end; k >= 0; k = c[static_cast<std::size_t>(k)].predecessor) {
    ++length;
  }
  const auto identity = [](double o) { return o; };
  const double median = chain_median(c, best_end, length, identity);
  // Inliers: within three robust standard deviations (1.4826 MAD) of the median, clamped to
  // [0.5, 2] interval sigmas (a short chain's MAD says little about the bearing noise; a
  // spurious pair that fits the chain loosely).
  const double mad =
      chain_median(c, best_end, length, [median](double o) { return std::abs(o - median); });
  const double robust_band = 3.0 * 1.4826 * mad;
  const double max_band = 2.0 * params.interval_sigma_deg;
  const double min_band = 0.5 * params.interval_sigma_deg;
  const double inlier_band =
      robust_band > max_band ? max_band : (robust_band < min_band ? min_band : robust_band);
  double sum = 0.0;
  std::uint32_t inliers = 0;
  for (std::int32_t k = best_end; k >= 0; k = c[static_cast<std::size_t>(k)].predecessor) {
    const double o = c[static_cast<std::size_t>(k)].offset_deg;
    if (std::abs(o - median) <= inlier_band) {
      sum += o;
      ++inliers;
    }
  }
  if (inliers < params.min_matched_edges) return std::unexpected(Error::not_found);
  const double mean = sum / inliers;
  double sq = 0.0;
  for (std::int32_t k = best_end; k >= 0; k = c[static_cast<std::size_t>(k)].predecessor) {
    const double o = c[static_cast<std::size_t>(k)].offset_deg;
    if (std::abs(o - median) <= inlier_band) sq += (o - mean) * (o - mean);
  }
  r.rotation_deg = mean;
  r.matched_edges = inliers;
  r.residual_rms_deg = std::sqrt(sq / inliers);
  r.confidence = r.overlap_edges > 0
                     ? static_cast<double>(inliers) / static_cast<double>(r.overlap_edges)
                     : 0.0;
  if (r.confidence > 1.0) r.confidence = 1.0;
  return r;
}

Result<std::uint32_t> add_to_view_profile(std::span<const EdgePoint> points, const StereoRig& rig,
                                          const ProfileParams& params, ViewProfile& out) noexcept {
  if (!rig_is_valid(rig) || !profile_params_valid(params)) {
    return std::unexpected(Error::invalid_argument);
  }
  const ProfileLayout layout = profile_layout(rig, params);
  if (layout.bins != out.bins || layout.channels != out.channels ||
      layout.first_bearing_deg != out.first_bearing_deg || params.bin_deg != out.bin_deg) {
    return std::unexpected(Error::invalid_argument);
  }
  const double width = static_cast<double>(rig.image.width);
  const double height = static_cast<double>(rig.image.height);
  const double cx = rig.left_centre.x_px;
  const double cy = rig.left_centre.y_px;
  const double f = rig.focal_length_mm;
  const double bands = static_cast<double>(params.elevation_bands);
  const double radius = params.spread_deg / params.bin_deg;
  const double margin = params.border_margin_px;
  std::uint32_t voted = 0;
  for (const EdgePoint& e : points) {
    const double x = static_cast<double>(e.x_px);
    const double y = static_cast<double>(e.y_px);
    if (!finite(x) || x < -0.5 || x > width - 0.5 || y < 0.0 || y >= height) {
      ++out.points_invalid;
      continue;
    }
    if (x < margin - 0.5 || x > width - 0.5 - margin || y < margin || y >= height - margin) {
      ++out.points_border;
      continue;
    }
    if (e.sign == EdgeSign::horizontal) {
      ++out.points_horizontal;
      continue;
    }
    const double xs = (x - cx) * rig.pixel_width_mm;
    const double ys = (cy - y) * rig.pixel_height_mm;
    const double azimuth = std::atan(xs / f) * (180.0 / kPi);
    const double elevation = std::atan2(ys, std::sqrt(xs * xs + f * f)) * (180.0 / kPi);
    // Shared linearly between the two nearest band centres (clamped at the outer ones).
    double v = (elevation - layout.bottom_elevation_deg) / layout.band_deg - 0.5;
    if (v < 0.0) v = 0.0;
    if (v > bands - 1.0) v = bands - 1.0;
    const double band_floor = std::floor(v);
    const std::size_t b0 = static_cast<std::size_t>(band_floor);
    const double frac = v - band_floor;
    const std::size_t b1 = b0 + 1 < params.elevation_bands ? b0 + 1 : b0;
    const std::size_t sign =
        params.separate_signs && e.sign == EdgeSign::negative ? params.elevation_bands : 0;
    float* row0 = out.weight.data() + (sign + b0) * ViewProfile::kMaxBins;
    float* row1 = out.weight.data() + (sign + b1) * ViewProfile::kMaxBins;
    // A tent of `radius` bins about the azimuth, normalised to a total of one; the bins cover
    // the image's azimuths and the tent's reach beyond them.
    const double u = (azimuth - layout.first_bearing_deg) / params.bin_deg;
    const std::int32_t k0 = static_cast<std::int32_t>(std::ceil(u - radius));
    const std::int32_t k1 = static_cast<std::int32_t>(std::floor(u + radius));
    double total = 0.0;
    for (std::int32_t k = k0; k <= k1; ++k) total += 1.0 - std::abs(k - u) / radius;
    if (!(total > 0.0) || k0 < 0 || k1 >= static_cast<std::int32_t>(out.bins)) {
      ++out.points_invalid;
      continue;
    }
    for (std::int32_t k = k0; k <= k1; ++k) {
      const double w = (1.0 - std::abs(k - u) / radius) / total;
      row0[k] += static_cast<float>(w * (1.0 - frac));
      row1[k] += static_cast<float>(w * frac);
    }
    ++out.points;
    ++voted;
  }
  return voted;
}

Result<std::uint32_t> build_view_profile(std::span<const EdgePoint> points, const StereoRig& rig,
                                         const ProfileParams& params, ViewProfile& out) noexcept {
  if (!rig_is_valid(rig) || !profile_params_valid(params)) {
    return std::unexpected(Error::invalid_argument);
  }
  const ProfileLayout layout = profile_layout(rig, params);
  if (!(layout.bins <= ViewProfile::kMaxBins) || !(layout.channels <= ViewProfile::kMaxChannels)) {
    return std::unexpected(Error::invalid_argument);
  }
  out.bins = layout.bins;
  out.channels = layout.channels;
  out.first_bearing_deg = layout.first_bearing_deg;
  out.bin_deg = params.bin_deg;
  out.points = 0;
  out.points_horizontal = 0;
  out.points_invalid = 0;
  out.points_border = 0;
  out.weight.fill(0.0f);
  return add_to_view_profile(points, rig, params, out);
}

Result<ViewRotation> measure_view_rotation_from_profiles(
    const ViewProfile& previous, const ViewProfile& current, double odometry_rotation_deg,
    const IntervalMatchParams& params) noexcept {
  const ProfileMatch m = profile_match(previous, current, odometry_rotation_deg, params);
  if (!m.ok) return std::unexpected(m.why);
  return m.rotation;
}

IntervalMatchParams weak_match_params(const IntervalMatchParams& params) noexcept {
  IntervalMatchParams weak = params;
  weak.profile.min_correlation = params.bare.min_correlation;
  weak.profile.max_runner_up_ratio = params.bare.max_runner_up_ratio;
  return weak;
}

bool is_bare_view(const ViewProfile& profile, const BareViewParams& params) noexcept {
  return profile.points < params.max_crossings;
}

ViewRotation measure_view_rotation_or_odometry(const TurnViewFeatures& previous,
                                               const TurnViewFeatures& current,
                                               const StereoRig& rig, double odometry_rotation_deg,
                                               const IntervalMatchParams& params,
                                               IntervalMatchScratch scratch) noexcept {
  const auto r = measure_view_rotation(previous.edges, current.edges, rig, odometry_rotation_deg,
                                       params, scratch);
  if (r) return *r;
  if (r.error() != Error::not_found || previous.profile == nullptr || current.profile == nullptr) {
    return odometry_rotation(odometry_rotation_deg, r.error());
  }
  ProfileMatch m =
      profile_match(*previous.profile, *current.profile, odometry_rotation_deg, params);
  if (m.ok) return m.rotation;
  if (m.why == Error::not_found && previous.weak_profile != nullptr &&
      current.weak_profile != nullptr &&
      (is_bare_view(*previous.profile, params.bare) ||
       is_bare_view(*current.profile, params.bare))) {
    m = profile_match(*previous.weak_profile, *current.weak_profile, odometry_rotation_deg,
                      weak_match_params(params));
    m.rotation.source = RotationSource::weak_profiles;
    if (m.ok) return m.rotation;
  }
  ViewRotation fallback = odometry_rotation(odometry_rotation_deg, m.why);
  fallback.profile_correlation = m.rotation.profile_correlation;
  fallback.profile_runner_up = m.rotation.profile_runner_up;
  fallback.overlap_points = m.rotation.overlap_points;
  return fallback;
}

ViewRotation measure_view_rotation_or_odometry(std::span<const ImageEdge> previous,
                                               std::span<const ImageEdge> current,
                                               const ViewProfile* previous_profile,
                                               const ViewProfile* current_profile,
                                               const StereoRig& rig, double odometry_rotation_deg,
                                               const IntervalMatchParams& params,
                                               IntervalMatchScratch scratch) noexcept {
  return measure_view_rotation_or_odometry(TurnViewFeatures{previous, previous_profile, nullptr},
                                           TurnViewFeatures{current, current_profile, nullptr}, rig,
                                           odometry_rotation_deg, params, scratch);
}

ViewRotation measure_view_rotation_or_odometry(std::span<const ImageEdge> previous,
                                               std::span<const ImageEdge> current,
                                               const StereoRig& rig, double odometry_rotation_deg,
                                               const IntervalMatchParams& params,
                                               IntervalMatchScratch scratch) noexcept {
  return measure_view_rotation_or_odometry(previous, current, nullptr, nullptr, rig,
                                           odometry_rotation_deg, params, scratch);
}

}  // namespace marvel::core::features
