// The replay session: the loaded sequence, the rig's current view and the fault switches.
#include "marvel/sim/sequence/replay.hpp"

#include <cmath>
#include <utility>

#include "angles.hpp"

namespace marvel::sim {

SequenceResult<std::shared_ptr<ReplaySession>> ReplaySession::open(Sequence sequence,
                                                                   hal::Clock& clock,
                                                                   ReplayConfig config) {
  const auto bad = [&](std::string key, std::string message) {
    return std::unexpected(SequenceError{.code = SequenceErrorCode::invalid_argument,
                                         .file = sequence.directory.string(),
                                         .line = 0,
                                         .column = 0,
                                         .key = std::move(key),
                                         .message = std::move(message)});
  };
  if (sequence.views.empty()) return bad("", "the sequence has no views");
  if (!(config.speed_deg_per_s > 0.0 && config.speed_deg_per_s <= 3600.0)) {
    return bad("speed_deg_per_s", "must be > 0 and <= 3600");
  }
  if (!(config.view_tolerance_deg >= 0.0 && config.view_tolerance_deg < 180.0)) {
    return bad("view_tolerance_deg", "must be >= 0 and < 180");
  }
  if (config.home_timeout_ns == 0) return bad("home_timeout_ns", "must be > 0");
  if (config.frame_period_ns == 0) return bad("frame_period_ns", "must be > 0");
  if (!std::isfinite(config.start_position_deg)) return bad("start_position_deg", "not finite");
  return std::shared_ptr<ReplaySession>(new ReplaySession(std::move(sequence), clock, config));
}

ReplaySession::ReplaySession(Sequence sequence, hal::Clock& clock, ReplayConfig config)
    : sequence_(std::move(sequence)), clock_(clock), config_(config) {
  current_view_ = view_near(config_.start_position_deg);
  last_view_ = current_view_.value_or(0);
  last_arrival_ns_ = clock_.now_ns();
}

std::optional<int> ReplaySession::view_near(double angle_deg) const noexcept {
  if (!std::isfinite(angle_deg)) return std::nullopt;
  std::optional<int> best;
  double best_error = 0.0;
  for (const SequenceView& view : sequence_.views) {
    const double error = std::fabs(detail::shortest_deg(view.commanded_angle_deg, angle_deg));
    if (!best || error < best_error) {
      best = view.index;
      best_error = error;
    }
  }
  if (best && best_error <= config_.view_tolerance_deg) return best;
  return std::nullopt;
}

void ReplaySession::arrive_at(int view, std::uint64_t now_ns) noexcept {
  current_view_ = view;
  last_view_ = view;
  if (now_ns > last_arrival_ns_) last_arrival_ns_ = now_ns;
}

}  // namespace marvel::sim
