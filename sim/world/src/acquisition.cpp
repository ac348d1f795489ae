// Acquisition plans with seeded turntable and odometry errors.
#include "marvel/sim/world/acquisition.hpp"

#include <cmath>
#include <numbers>

#include "marvel/sim/world/random.hpp"

namespace marvel::sim::world {

AcquisitionPlan acquisition_plan(const AcquisitionParams& params, std::uint64_t seed) {
  AcquisitionPlan plan;
  plan.mode = params.mode;
  int views = params.views;
  if (views == 0) views = params.mode == AcquisitionMode::turntable ? 8 : 18;
  if (views < 1) return plan;
  plan.step_deg = params.step_deg != 0 ? params.step_deg : 360.0 / views;
  Rng rng(mix_seed(seed, 0xACC0));
  if (params.mode == AcquisitionMode::turntable) {
    for (int k = 0; k < views; ++k) {
      ViewAngles v;
      v.commanded_deg = plan.step_deg * k;
      const double e = params.turntable_max_error_deg * (2.0 * rng.uniform() - 1.0);
      v.true_deg = v.commanded_deg + (k == 0 ? 0.0 : e);
      v.reported_deg = v.commanded_deg;
      plan.views.push_back(v);
    }
    return plan;
  }
  const double scale = params.odometry_max_scale * (2.0 * rng.uniform() - 1.0);
  double true_deg = 0, reported_deg = 0;
  for (int k = 0; k < views; ++k) {
    ViewAngles v;
    v.commanded_deg = plan.step_deg * k;
    if (k > 0) {
      true_deg += plan.step_deg * (1.0 + scale) + params.odometry_sigma_deg * rng.normal();
      double step = plan.step_deg + params.encoder_sigma_deg * rng.normal();
      if (params.encoder_resolution_deg > 0) {
        step = std::round(step / params.encoder_resolution_deg) * params.encoder_resolution_deg;
      }
      reported_deg += step;
    }
    v.true_deg = true_deg;
    v.reported_deg = reported_deg;
    plan.views.push_back(v);
  }
  return plan;
}

AcquisitionPlan acquisition_plan(AcquisitionMode mode, int views, std::uint64_t seed) {
  AcquisitionParams params;
  params.mode = mode;
  params.views = views;
  return acquisition_plan(params, seed);
}

Pose view_pose(const Pose& visit_pose, const ViewAngles& view) {
  Pose p = visit_pose;
  p.heading_rad += view.true_deg * std::numbers::pi / 180.0;
  return p;
}

}  // namespace marvel::sim::world
