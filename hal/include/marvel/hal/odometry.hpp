// HAL interface: the robot base's odometry (planar pose and increments).
#pragma once

#include <cstdint>

#include "marvel/hal/error.hpp"

namespace marvel::hal {

/// A planar pose: position in metres, heading in radians (counter-clockwise, x axis = 0).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double theta_rad = 0.0;
};

/// One odometry reading.
struct OdometrySample {
  Pose2 pose;       ///< Pose in the odometry frame (origin where reset() was called).
  Pose2 increment;  ///< Motion since the previous read(), in the previous pose's frame.
  std::uint64_t timestamp_ns = 0;  ///< Monotonic time the estimate refers to.
};

/// Dead-reckoning odometry. Values are what the base reports, with its errors (the thesis
/// measures rotations from the images instead, 2.3.5). Non-blocking.
class Odometry {
 public:
  virtual ~Odometry() = default;

  /// The newest estimate. Errors: not_ready (no data yet), timeout (data stale beyond the
  /// device's limit), io_error.
  virtual Result<OdometrySample> read() = 0;
  /// Sets the current pose to the origin. Errors: not_supported, io_error.
  virtual Result<void> reset() = 0;
};

}  // namespace marvel::hal
