// Reports on the firmware's static core arenas.
#include "core_arenas.hpp"

namespace marvel::firmware {

namespace {
template <std::size_t I = 0>
std::expected<ArenaInfo, core::Error> arena_info(std::string_view name) {
  constexpr const core::CapacityProfile& kProfile = *core::kCapacityProfiles[I];
  if (kProfile.name == name) {
    return ArenaInfo{.profile = &kProfile,
                     .bytes = core::kArenaBytes<*core::kCapacityProfiles[I]>,
                     .address = ArenaSlot<*core::kCapacityProfiles[I]>::address()};
  }
  if constexpr (I + 1 < core::kCapacityProfiles.size()) {
    return arena_info<I + 1>(name);
  } else {
    return std::unexpected(core::Error::not_found);
  }
}
}  // namespace

std::expected<ArenaInfo, core::Error> core_arena_info(std::string_view name) {
  return arena_info(name);
}

std::array<std::size_t, core::kCapacityProfiles.size()> compiled_arena_bytes() {
  return []<std::size_t... I>(std::index_sequence<I...>) {
    return std::array<std::size_t, sizeof...(I)>{core::kArenaBytes<*core::kCapacityProfiles[I]>...};
  }
  (std::make_index_sequence<core::kCapacityProfiles.size()>{});
}

}  // namespace marvel::firmware
