// Acquisition plans: the commanded, true and reported rotation of each view of a data set
// (turntable at 45 deg steps, or a robot turning in place at 20 deg steps; Section 2.3.5).
#pragma once

#include <cstdint>
#include <vector>

#include "marvel/sim/world/scene.hpp"

namespace marvel::sim::world {

enum class AcquisitionMode : std::uint8_t {
  turntable,   ///< Stepper turntable: each view's true angle is within max_error of command.
  robot_turn,  ///< The robot turns in place: slip makes the true turn differ from odometry.
};

/// Error model of the rotation. Angles in degrees; positive rotation is counter-clockwise seen
/// from above (a left turn), so view k looks at heading + true_deg[k].
struct AcquisitionParams {
  AcquisitionMode mode = AcquisitionMode::turntable;
  int views = 0;        ///< 0: 8 for the turntable, 18 for the robot.
  double step_deg = 0;  ///< 0: 360 / views.
  /// Turntable: true = commanded + e, e uniform in [-max, max], independent per view (the
  /// stepper is absolute). View 0 has no error (it defines the data set's frame).
  double turntable_max_error_deg = 2.0;
  /// Robot: per step, true increment = commanded * (1 + scale) + N(0, sigma), with `scale` drawn
  /// once per data set uniform in [-max_scale, max_scale] (wheel slip); errors accumulate.
  double odometry_sigma_deg = 0.8;
  double odometry_max_scale = 0.03;
  /// Robot: the reported (odometry) angle is the commanded one quantised to this resolution
  /// plus N(0, encoder_sigma): it carries the slip error relative to the truth.
  double encoder_resolution_deg = 0.1;
  double encoder_sigma_deg = 0.1;
};

/// Rotation of one view relative to view 0 (all cumulative, degrees).
struct ViewAngles {
  double commanded_deg = 0;  ///< What the controller asked for: k * step.
  double true_deg = 0;       ///< What really happened (use for rendering / ground truth).
  double reported_deg = 0;   ///< What the turntable or odometry reports to the firmware.
};

struct AcquisitionPlan {
  AcquisitionMode mode = AcquisitionMode::turntable;
  double step_deg = 45;
  std::vector<ViewAngles> views;
};

/// A deterministic plan for `seed`. Invalid counts (views < 1) give an empty plan.
[[nodiscard]] AcquisitionPlan acquisition_plan(const AcquisitionParams& params, std::uint64_t seed);
/// Shorthand with the default error model of `mode`; views 0 means the mode's default.
[[nodiscard]] AcquisitionPlan acquisition_plan(AcquisitionMode mode, int views, std::uint64_t seed);

/// The true rig pose of a view: the visit pose rotated by the view's true angle.
[[nodiscard]] Pose view_pose(const Pose& visit_pose, const ViewAngles& view);

}  // namespace marvel::sim::world
