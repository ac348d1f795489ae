// Lookup of capacity profiles by name.
#include "marvel/core/capacity.hpp"

namespace marvel::core {

Result<const CapacityProfile*> find_capacity_profile(std::string_view name) noexcept {
  for (const CapacityProfile* profile : kCapacityProfiles) {
    if (profile->name == name) return profile;
  }
  return std::unexpected(Error::not_found);
}

}  // namespace marvel::core
