// Loop closure of a robot turning in place through a full circle (2.3.5, see view_assembly.hpp).
#include "marvel/core/features/view_assembly.hpp"

#include <cmath>
#include <cstdint>

namespace marvel::core::features {
namespace {

// The closing step's search window at most (measure_view_rotation accepts less than 90).
constexpr double kMaxClosingWindowDeg = 45.0;

}  // namespace

Result<LoopClosure> close_turn_loop(std::span<ViewRotation> steps,
                                    const LoopClosureParams& params) noexcept {
  const double full = params.full_turn_deg;
  if (steps.empty() || !std::isfinite(full) || full == 0.0 ||
      !std::isfinite(params.max_residual_deg) || params.max_residual_deg < 0.0 ||
      !std::isfinite(params.max_correction_deg) || params.max_correction_deg < 0.0) {
    return std::unexpected(Error::invalid_argument);
  }
  LoopClosure c;
  c.steps = static_cast<std::uint32_t>(steps.size());
  double unmeasured_sum = 0.0;
  for (const ViewRotation& s : steps) {
    if (!std::isfinite(s.rotation_deg)) return std::unexpected(Error::invalid_argument);
    if (s.measured) {
      ++c.measured;
      c.measured_sum_deg += s.rotation_deg;
      continue;
    }
    // The weight is the odometry rotation; it must turn the same way as the full turn.
    if (!(s.rotation_deg * full > 0.0)) return std::unexpected(Error::invalid_argument);
    unmeasured_sum += s.rotation_deg;
  }
  c.residual_deg = full - c.measured_sum_deg - unmeasured_sum;
  if (c.measured == c.steps) {
    c.consistent = std::abs(c.residual_deg) <= params.max_residual_deg;
    if (c.consistent && params.spread_measured_residual) {
      c.spread_deg = c.residual_deg / static_cast<double>(c.steps);
      for (ViewRotation& s : steps) s.rotation_deg += c.spread_deg;
    }
    return c;
  }
  // Each unmeasured step is scaled by the same factor: the residual shared by odometry angle.
  const double scale = (full - c.measured_sum_deg) / unmeasured_sum;
  for (const ViewRotation& s : steps) {
    if (s.measured) continue;
    const double change = std::abs(s.rotation_deg * (scale - 1.0));
    if (change > c.max_correction_deg) c.max_correction_deg = change;
  }
  c.consistent = scale > 0.0 && c.max_correction_deg <= params.max_correction_deg;
  if (!c.consistent) return c;
  for (ViewRotation& s : steps) {
    if (s.measured) continue;
    s.rotation_deg *= scale;
    s.source = RotationSource::loop_closure;
    ++c.corrected;
  }
  return c;
}

ViewRotation measure_closing_rotation(std::span<const ViewRotation> steps,
                                      const TurnViewFeatures& last, const TurnViewFeatures& first,
                                      const StereoRig& rig, const IntervalMatchParams& params,
                                      const LoopClosureParams& closure,
                                      IntervalMatchScratch scratch) noexcept {
  double sum_deg = 0.0;
  double unmeasured = 0.0;
  for (const ViewRotation& s : steps) {
    sum_deg += s.rotation_deg;
    if (!s.measured) unmeasured += 1.0;
  }
  IntervalMatchParams widened = params;
  const double window = params.odometry_tolerance_deg * std::sqrt(1.0 + unmeasured);
  widened.odometry_tolerance_deg = window < kMaxClosingWindowDeg ? window : kMaxClosingWindowDeg;
  // A non-finite prediction (or tolerance) is measure_view_rotation_or_odometry's
  // invalid_argument.
  return measure_view_rotation_or_odometry(last, first, rig, closure.full_turn_deg - sum_deg,
                                           widened, scratch);
}

}  // namespace marvel::core::features
