// The replay odometry: the recorded, noisy odometry of the view the rig last arrived at.
#include "marvel/sim/sequence/replay.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace marvel::sim {
namespace {

/// `pose` expressed in the frame of `frame` (frame^-1 * pose).
hal::Pose2 relative(const hal::Pose2& frame, const hal::Pose2& pose) noexcept {
  const double dx = pose.x_m - frame.x_m, dy = pose.y_m - frame.y_m;
  const double c = std::cos(frame.theta_rad), s = std::sin(frame.theta_rad);
  return {.x_m = c * dx + s * dy,
          .y_m = -s * dx + c * dy,
          .theta_rad = pose.theta_rad - frame.theta_rad};
}

}  // namespace

ReplayOdometry::ReplayOdometry(std::shared_ptr<ReplaySession> session)
    : session_(std::move(session)) {}

hal::Result<hal::OdometrySample> ReplayOdometry::read() {
  const auto& views = session_->sequence().views;
  const auto& recorded = views[static_cast<std::size_t>(session_->last_view())].odometry;
  if (!recorded) return std::unexpected(hal::Error::not_supported);
  const hal::Pose2 pose = relative(origin_, recorded->pose);
  hal::OdometrySample sample{
      .pose = pose,
      .increment = relative(last_read_, pose),
      .timestamp_ns = std::max(session_->last_arrival_ns(), last_timestamp_ns_)};
  last_read_ = pose;
  last_timestamp_ns_ = sample.timestamp_ns;
  return sample;
}

hal::Result<void> ReplayOdometry::reset() {
  const auto& views = session_->sequence().views;
  const auto& recorded = views[static_cast<std::size_t>(session_->last_view())].odometry;
  if (!recorded) return std::unexpected(hal::Error::not_supported);
  origin_ = recorded->pose;
  last_read_ = {};
  return {};
}

}  // namespace marvel::sim
