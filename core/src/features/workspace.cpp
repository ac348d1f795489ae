// Compile check of the features workspace for every capacity profile (and its size).
#include "marvel/core/features/workspace.hpp"

namespace marvel::core::features {

// Instantiating the workspace type for each profile checks its static_asserts at build time.
static_assert(sizeof(FeaturesWorkspace<profiles::thesis_288x227>) > 0);
static_assert(sizeof(FeaturesWorkspace<profiles::vga_640x480>) > 0);

}  // namespace marvel::core::features
