// Reports on the firmware's static core arenas.
#include "core_arenas.hpp"

namespace marvel::firmware {

std::expected<ArenaInfo, core::Error> core_arena_info(std::string_view name) {
  return with_core_arena(name, [](auto& arena) {
    return ArenaInfo{.profile = &arena.kProfile, .bytes = sizeof(arena), .address = &arena};
  });
}

std::array<std::size_t, core::kCapacityProfiles.size()> compiled_arena_bytes() {
  return []<std::size_t... I>(std::index_sequence<I...>) {
    return std::array<std::size_t, sizeof...(I)>{core::kArenaBytes<*core::kCapacityProfiles[I]>...};
  }
  (std::make_index_sequence<core::kCapacityProfiles.size()>{});
}

}  // namespace marvel::firmware
