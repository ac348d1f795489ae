// Stage name lookup for the perf counters.
#include "marvel/core/perf.hpp"

namespace marvel::core {

std::optional<Stage> stage_from_name(std::string_view name) noexcept {
  for (std::size_t i = 0; i < kStageCount; ++i) {
    if (kStageNames[i] == name) return static_cast<Stage>(i);
  }
  return std::nullopt;
}

}  // namespace marvel::core
