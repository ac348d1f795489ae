// Per-stage performance counters: min/mean/max durations and budget overruns, allocation-free.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace marvel::core {

/// The pipeline stages that are timed and budgeted (board file section [budgets_ms]).
enum class Stage : std::uint8_t {
  acquire,         ///< Turntable move plus stereo capture of one view.
  edges,           ///< Multi-scale LoG zero crossings and contour linking (3.1, 3.3).
  matching,        ///< Disparity-space matching of one pair (3.1-3.5).
  vertical_edges,  ///< 3-D line fitting and vertical-edge selection (2.3.4).
  view_assembly,   ///< Rotating views into one 360-degree set (2.3.5).
  floor_grid,      ///< Floor projection and occupancy grid (4.2-4.4).
  recognition,     ///< Recognition against the candidate models (5, 6).
  model_update,    ///< Model update (7, App. B).
  persistence,     ///< Saving the model database.
};

inline constexpr std::size_t kStageCount = 9;

/// Stable stage names, as used for board budget keys and reports.
inline constexpr std::array<std::string_view, kStageCount> kStageNames{
    "acquire",    "edges",       "matching",     "vertical_edges", "view_assembly",
    "floor_grid", "recognition", "model_update", "persistence",
};

[[nodiscard]] constexpr std::string_view to_string(Stage stage) noexcept {
  return kStageNames[static_cast<std::size_t>(stage)];
}

/// The stage called `name`, if any.
[[nodiscard]] std::optional<Stage> stage_from_name(std::string_view name) noexcept;

/// Statistics of one stage. Durations in nanoseconds of the monotonic clock.
struct StageStats {
  std::uint64_t samples = 0;
  std::uint64_t total_ns = 0;
  std::uint64_t min_ns = 0;  ///< Meaningful when samples > 0.
  std::uint64_t max_ns = 0;
  std::uint64_t budget_ns = 0;  ///< 0 = no budget.
  std::uint64_t overruns = 0;   ///< Samples longer than budget_ns.
  std::uint64_t last_ns = 0;

  [[nodiscard]] constexpr std::uint64_t mean_ns() const noexcept {
    return samples == 0 ? 0 : total_ns / samples;
  }
};

/// Counters for every stage. `record` is O(1), noexcept and allocation-free, so it can run on
/// the real-time path. The durations come from the caller (core reads no clock); see
/// hal/stage_timer.hpp for the scoped timer over the monotonic clock.
class PerfCounters {
 public:
  /// Sets the budget of a stage (0 disables overrun counting for it).
  constexpr void set_budget(Stage stage, std::uint64_t budget_ns) noexcept {
    stats_[index(stage)].budget_ns = budget_ns;
  }

  /// Records one run of `stage` that took `elapsed_ns`.
  constexpr void record(Stage stage, std::uint64_t elapsed_ns) noexcept {
    StageStats& s = stats_[index(stage)];
    if (s.samples == 0 || elapsed_ns < s.min_ns) s.min_ns = elapsed_ns;
    if (elapsed_ns > s.max_ns) s.max_ns = elapsed_ns;
    s.total_ns += elapsed_ns;
    s.last_ns = elapsed_ns;
    ++s.samples;
    if (s.budget_ns != 0 && elapsed_ns > s.budget_ns) ++s.overruns;
  }

  [[nodiscard]] constexpr const StageStats& stats(Stage stage) const noexcept {
    return stats_[index(stage)];
  }

  /// Sum of overruns over all stages.
  [[nodiscard]] constexpr std::uint64_t total_overruns() const noexcept {
    std::uint64_t n = 0;
    for (const StageStats& s : stats_) n += s.overruns;
    return n;
  }

  /// Clears the samples of every stage; budgets are kept.
  constexpr void reset_samples() noexcept {
    for (StageStats& s : stats_) s = StageStats{.budget_ns = s.budget_ns};
  }

 private:
  static constexpr std::size_t index(Stage stage) noexcept {
    return static_cast<std::size_t>(stage);
  }
  std::array<StageStats, kStageCount> stats_{};
};

}  // namespace marvel::core
