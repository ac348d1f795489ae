// The firmware's static core arenas, one per compiled capacity profile, chosen by profile name.
#pragma once

#include <array>
#include <cstddef>
#include <expected>
#include <new>
#include <string_view>
#include <type_traits>
#include <utility>

#include "marvel/core/arena.hpp"
#include "marvel/core/capacity.hpp"
#include "marvel/core/error.hpp"

namespace marvel::firmware {

/// The static arena of profile P: zero storage with static duration (BSS), one slot per compiled
/// profile for the whole process, in which the arena is constructed in place on first use (at
/// boot; placement new, no heap). Only the board's profile is ever constructed; the others cost
/// untouched zero pages. (The arena holds Eigen types, which are not literal, so it cannot be
/// constinit itself.) Not thread-safe: the main loop owns it.
template <const core::CapacityProfile& P>
class ArenaSlot {
 public:
  /// The arena, constructed on the first call.
  static core::CoreArena<P>& get() {
    static core::CoreArena<P>* const arena =
        ::new (static_cast<void*>(storage_)) core::CoreArena<P>();
    return *arena;
  }
  /// Where the arena lives, without constructing it.
  static const void* address() noexcept { return storage_; }

 private:
  alignas(core::CoreArena<P>) static inline std::byte storage_[sizeof(core::CoreArena<P>)];
};

template <const core::CapacityProfile& P>
core::CoreArena<P>& core_arena() {
  return ArenaSlot<P>::get();
}

/// Calls `f(core_arena<P>)` for the compiled profile P named `name` and returns f's result; or
/// core::Error::not_found when no profile in core::kCapacityProfiles has that name. `f` must
/// return the same type for every profile (a generic lambda usually does). Instantiates the
/// arena of every compiled profile.
template <std::size_t I = 0, class F>
auto with_core_arena(std::string_view name, F&& f) {
  static_assert(I < core::kCapacityProfiles.size());
  using Result = std::invoke_result_t<F&, core::CoreArena<*core::kCapacityProfiles[0]>&>;
  using Out = std::expected<Result, core::Error>;
  constexpr const core::CapacityProfile& kProfile = *core::kCapacityProfiles[I];
  if (kProfile.name == name) {
    if constexpr (std::is_void_v<Result>) {
      f(core_arena<kProfile>());
      return Out{};
    } else {
      return Out{f(core_arena<kProfile>())};
    }
  }
  if constexpr (I + 1 < core::kCapacityProfiles.size()) {
    return with_core_arena<I + 1>(name, std::forward<F>(f));
  } else {
    return Out{std::unexpect, core::Error::not_found};
  }
}

/// What the boot report says about the arena of the board's profile.
struct ArenaInfo {
  const core::CapacityProfile* profile = nullptr;
  std::size_t bytes = 0;          ///< sizeof(core::CoreArena<*profile>).
  const void* address = nullptr;  ///< Start of the static object.
};

/// The static arena of the profile called `name`. Error: not_found.
[[nodiscard]] std::expected<ArenaInfo, core::Error> core_arena_info(std::string_view name);

/// Bytes of the static arena of every compiled profile, in core::kCapacityProfiles order.
[[nodiscard]] std::array<std::size_t, core::kCapacityProfiles.size()> compiled_arena_bytes();

}  // namespace marvel::firmware
