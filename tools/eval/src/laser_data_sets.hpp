// MARVEL data sets from real laser logs (thesis Ch. 8 protocol on real data): scan endpoints taken
// around a pose, in that pose's frame, on the floor grid, thinned to the size of a stereo data set.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "carmen_log.hpp"
#include "marvel/core/features/floor_grid.hpp"
#include "marvel/core/transform2.hpp"
#include "marvel/hal/odometry.hpp"

namespace marvel::eval {

/// A planar pose in the world (metres, radians), the log's convention: x forward, y left.
using WorldPose = hal::Pose2;

/// How scans become data sets. Documented in the evaluation report.
struct LaserDataSetParams {
  double grid_size_ft = 1.0;  ///< Floor grid square (thesis 4.3: 1 ft).
  /// A new data set is taken each time the robot has travelled this far along its path (or
  /// turned by turn_spacing_rad) since the last one.
  double spacing_m = 3.0;
  double turn_spacing_rad = 1.5707963267948966;
  /// Scans whose path position lies within this distance before or after the data set's pose
  /// are merged into it (the laser sees 180 deg; the stereo turntable saw 360 deg).
  /// 3.5 m (was 1 m): more of the room's outline per data set, fewer look-alike corridor
  /// pieces. 5 m (was 3.5 m): the laser sees only the half plane ahead, so it takes about this
  /// much path for a data set to hold the surroundings a turntable saw from one stop; the
  /// consecutive data sets of a corridor then share enough of it for the recognition test at
  /// the right pose (the misses at 3.5 m were mostly single near misses at the right pose, data
  /// fraction 0.75-0.8). Measured on the four logs (docs/recognition.md).
  double window_m = 5.0;
  double min_range_m = 0.05;  ///< Shorter returns are dropped.
  /// Longer returns (and max-range "no return" values) are dropped. 20 m (was 8 m) keeps the
  /// far ends of corridors, which tell one stretch of corridor from the next.
  double max_range_m = 20.0;
  std::uint32_t beam_stride = 1;  ///< Every beam_stride-th beam is used.
  std::uint32_t min_hits = 3;     ///< A square needs this many endpoints to count as occupied.
  /// ... from at least this many distinct scans (1: any; 2 measured: no better on the four logs).
  std::uint32_t min_scans = 1;
  /// Thinning: at most this many squares are kept, those with the most endpoints (ties by
  /// square index), so a data set is the size of a stereo one.
  std::size_t max_points = 300;
  /// Where a kept square's data point lies: its centre (the thesis' representation), or the
  /// mean of the endpoints that fell into it (the stereo data sets' feature_mean: the square is
  /// still marked once, with weight 1; only the point keeps where the laser measured). On: more
  /// recall on three of the four logs (the two grids' quantisation no longer pushes a wall's
  /// points of data and model up to sqrt(2) squares apart, beyond the test's 1-square radius);
  /// the look-alike false positives it brought on aces are refused by the location estimate's
  /// gate (LaserLoopParams::gate_sigmas; docs/recognition.md).
  bool endpoint_mean = true;
};

/// One data set made from a log.
struct LaserDataSet {
  std::uint32_t index = 0;     ///< Order in the log (time order).
  WorldPose pose;              ///< True (corrected) pose of the data set's frame.
  std::size_t first_scan = 0;  ///< Scans merged: [first_scan, last_scan].
  std::size_t last_scan = 0;
  std::size_t centre_scan = 0;  ///< The scan whose pose is the frame.
  double timestamp_s = 0.0;
  std::uint32_t endpoints = 0;  ///< Endpoints that fell in the kept squares.
  std::uint32_t occupied = 0;   ///< Squares with >= min_hits endpoints before thinning.
  /// One point per kept grid square in the data set's MARVEL frame (feet; x to the right, y
  /// forward: the log's y axis is MARVEL's -x), weight 1 (4.4): the square's centre, or the
  /// mean of its endpoints (LaserDataSetParams::endpoint_mean).
  std::vector<core::features::DataPoint> points;
};

/// The MARVEL frame of the log pose `frame` (x to the right, y forward: the log's robot frame,
/// x forward and y left, turned by -90 deg) as a pose in the world, in feet: applied to a point
/// of that frame it gives the point's world position (feet).
[[nodiscard]] core::Transform2 marvel_frame_in_world(const WorldPose& frame) noexcept;
/// Maps a point of the log's world into the MARVEL frame of `frame` (feet).
[[nodiscard]] core::features::DataPoint world_to_marvel(const WorldPose& frame, double x_m,
                                                        double y_m) noexcept;
/// The true rigid transform from data-set frame `data` into data-set frame `model` (MARVEL
/// frames, feet, radians wrapped): p_model = R p_data + t, i.e. the true pose of the data set's
/// frame in the model's frame.
[[nodiscard]] core::Transform2 true_transform(const WorldPose& data,
                                              const WorldPose& model) noexcept;

/// Cuts the scans into data sets (time order). Deterministic.
[[nodiscard]] std::vector<LaserDataSet> make_laser_data_sets(const std::vector<LaserScan>& scans,
                                                             const LaserDataSetParams& params);

}  // namespace marvel::eval
