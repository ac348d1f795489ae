// Weighted least-squares transform refinement about the operating point (thesis 5.2, App. A).
#include "marvel/core/recognition/refine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "marvel/core/eigen.hpp"

namespace marvel::core::recognition {
namespace {

// One matching pass with the weighted normal equations of App. A accumulated on the way:
// A = J^T W J, b = J^T W (d - m^), J = [1 0 -(m^y - y0); 0 1 (m^x - x0)] per matched point.
struct Pass {
  MatchSums sums{};
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
};

// One pass over the model transformed by t; `find(i, x, y)` gives model point i's nearest data
// point from its transformed position.
template <bool kNormalEquations, class Find>
Pass accumulate_with(std::span<const PlanePoint> model, const PointIndex& data, const Transform2& t,
                     Find&& find) noexcept {
  Pass pass;
  const double c = std::cos(t.theta_rad);
  const double s = std::sin(t.theta_rad);
  double a02 = 0.0, a12 = 0.0, a22 = 0.0, sw = 0.0, b0 = 0.0, b1 = 0.0, b2 = 0.0;
  const std::span<const PlanePoint> d = data.points();
  for (std::size_t i = 0; i < model.size(); ++i) {
    const PlanePoint& m = model[i];
    const double rx = c * m.x_ft - s * m.y_ft;  // rotated, before translation
    const double ry = s * m.x_ft + c * m.y_ft;
    const double x = rx + t.x_ft;
    const double y = ry + t.y_ft;
    const Nearest hit = find(i, x, y);
    if (!hit.found()) continue;
    const double w = m.weight;
    pass.sums.matched_weight += w;
    ++pass.sums.matched;
    pass.sums.weighted_sq += w * hit.distance2_ft2;
    if constexpr (kNormalEquations) {
      const double ex = d[hit.slot].x_ft - x;
      const double ey = d[hit.slot].y_ft - y;
      const double jx = -ry;  // d(m^x)/d(theta)
      const double jy = rx;   // d(m^y)/d(theta)
      sw += w;
      a02 += w * jx;
      a12 += w * jy;
      a22 += w * (jx * jx + jy * jy);
      b0 += w * ex;
      b1 += w * ey;
      b2 += w * (jx * ex + jy * ey);
    }
  }
  if constexpr (kNormalEquations) {
    pass.a << sw, 0.0, a02, 0.0, sw, a12, a02, a12, a22;
    pass.b << b0, b1, b2;
  }
  return pass;
}

// A pass searching the data index; each answer is kept in `hits` when given.
template <bool kNormalEquations>
Pass accumulate(std::span<const PlanePoint> model, const PointIndex& data, const Transform2& t,
                double radius_ft, std::span<Nearest> hits = {}) noexcept {
  const PointIndex::Searcher search = data.searcher(radius_ft);
  const bool keep = !hits.empty();
  return accumulate_with<kNormalEquations>(model, data, t, [&](std::size_t i, double x, double y) {
    const Nearest hit = search.nearest(x, y);
    if (keep) hits[i] = hit;
    return hit;
  });
}

// A pass at radius_ft from the answers `hits` of the same transform at a radius not smaller:
// the nearest point within the larger radius is the answer when it is within radius_ft (equal
// distances resolve to the same lowest source), otherwise there is none. `hits` is narrowed.
Pass accumulate_from_hits(std::span<const PlanePoint> model, const PointIndex& data,
                          const Transform2& t, double radius_ft, std::span<Nearest> hits) noexcept {
  const double r2 = radius_ft * radius_ft;
  return accumulate_with<true>(model, data, t, [&](std::size_t i, double, double) {
    Nearest& hit = hits[i];
    if (hit.found() && !(hit.distance2_ft2 <= r2)) hit = Nearest{};
    return hit;
  });
}

bool solve(const Pass& pass, const Transform2& t, Transform2& next) noexcept {
  if (pass.sums.matched < 2) return false;
  Eigen::Matrix3d inverse;
  bool invertible = false;
  // Determinant threshold relative to the scale of the system (weights and lever arms).
  const double scale = pass.a(0, 0) * pass.a(0, 0) * std::max(pass.a(2, 2), 1e-300);
  pass.a.computeInverseWithCheck(inverse, invertible, 1e-12 * scale);
  if (!invertible) return false;
  const Eigen::Vector3d delta = inverse * pass.b;
  if (!delta.allFinite()) return false;
  next = {t.x_ft + delta(0), t.y_ft + delta(1), t.theta_rad + delta(2)};
  return true;
}

}  // namespace

std::string_view to_string(StopReason reason) noexcept {
  switch (reason) {
    case StopReason::variance_small: return "variance_small";
    case StopReason::variance_change_small: return "variance_change_small";
    case StopReason::variance_rose: return "variance_rose";
    case StopReason::iteration_limit: return "iteration_limit";
    case StopReason::degenerate: return "degenerate";
  }
  return "unknown";
}

double MatchSums::variance_ft2() const noexcept {
  if (matched < 2) return std::numeric_limits<double>::infinity();
  return weighted_sq / static_cast<double>(matched - 1);
}

MatchSums match_model(std::span<const PlanePoint> model, const PointIndex& data,
                      const Transform2& model_to_data, double radius_ft) noexcept {
  return accumulate<false>(model, data, model_to_data, radius_ft).sums;
}

std::uint32_t count_matched_data(std::span<const PlanePoint> data, const PointIndex& model,
                                 const Transform2& model_to_data, double radius_ft) noexcept {
  const Transform2 data_to_model = inverse(model_to_data);
  const double c = std::cos(data_to_model.theta_rad);
  const double s = std::sin(data_to_model.theta_rad);
  std::uint32_t matched = 0;
  for (const PlanePoint& p : data) {
    const double x = c * p.x_ft - s * p.y_ft + data_to_model.x_ft;
    const double y = s * p.x_ft + c * p.y_ft + data_to_model.y_ft;
    if (model.nearest(x, y, radius_ft).found()) ++matched;
  }
  return matched;
}

bool least_squares_step(std::span<const PlanePoint> model, const PointIndex& data,
                        const Transform2& model_to_data, double radius_ft, Transform2& next,
                        MatchSums& sums) noexcept {
  const Pass pass = accumulate<true>(model, data, model_to_data, radius_ft);
  sums = pass.sums;
  return solve(pass, model_to_data, next);
}

Refinement refine_alignment(std::span<const PlanePoint> model, double model_total_weight,
                            const PointIndex& data, const Transform2& initial,
                            const RecognitionParams& params) noexcept {
  return refine_alignment(model, model_total_weight, data, initial, params, {});
}

Refinement refine_alignment(std::span<const PlanePoint> model, double model_total_weight,
                            const PointIndex& data, const Transform2& initial,
                            const RecognitionParams& params, std::span<Nearest> hits) noexcept {
  Refinement out;
  // The answers of the current transform and of the trial one (swapped when it is accepted).
  const bool reuse = hits.size() >= 2 * model.size();
  std::span<Nearest> current_hits = reuse ? hits.first(model.size()) : std::span<Nearest>{};
  std::span<Nearest> trial_hits =
      reuse ? hits.subspan(model.size(), model.size()) : std::span<Nearest>{};
  out.model_to_data = initial;
  const double g2 = params.grid_size_ft * params.grid_size_ft;
  const double delta1 = params.variance_small_squares2 * g2;
  const double delta2 = params.variance_change_squares2 * g2;
  Transform2 t = initial;
  const std::uint32_t radii = std::min<std::uint32_t>(params.search_radius_count, kMaxSearchRadii);
  for (std::uint32_t k = 0; k < radii; ++k) {
    RadiusPass& pass = out.passes[k];
    pass.radius_ft = search_radius_ft(params, k);
    Pass current = reuse && k > 0 && pass.radius_ft <= out.passes[k - 1].radius_ft
                       ? accumulate_from_hits(model, data, t, pass.radius_ft, current_hits)
                       : accumulate<true>(model, data, t, pass.radius_ft, current_hits);
    if (k == 0) {
      out.initial_matched_weight = current.sums.matched_weight;
      if (current.sums.matched_weight < params.early_reject_model_fraction * model_total_weight) {
        out.rejected_early = true;
        pass.sums = current.sums;
        pass.variance_ft2 = current.sums.variance_ft2();
        out.pass_count = 1;
        return out;
      }
    }
    pass.stop = StopReason::iteration_limit;
    for (std::uint32_t it = 0; it < params.max_iterations_per_radius; ++it) {
      Transform2 next;
      if (!solve(current, t, next)) {
        pass.stop = StopReason::degenerate;
        break;
      }
      const Pass trial = accumulate<true>(model, data, next, pass.radius_ft, trial_hits);
      const double s_old = current.sums.variance_ft2();
      const double s_new = trial.sums.variance_ft2();
      if (!(s_new <= s_old)) {
        pass.stop = StopReason::variance_rose;  // the update is undone
        break;
      }
      t = next;
      current = trial;
      std::swap(current_hits, trial_hits);
      ++pass.updates;
      if (s_new < delta1) {
        pass.stop = StopReason::variance_small;
        break;
      }
      if (s_old - s_new < delta2) {
        pass.stop = StopReason::variance_change_small;
        break;
      }
    }
    pass.sums = current.sums;
    pass.variance_ft2 = current.sums.variance_ft2();
    out.updates += pass.updates;
    out.pass_count = k + 1;
  }
  t.theta_rad = wrap_angle(t.theta_rad);
  out.model_to_data = t;
  return out;
}

}  // namespace marvel::core::recognition
