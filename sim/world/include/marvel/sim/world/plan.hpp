// Top-down plans of a scene (room, doors, windows, furniture, visit poses) as SVG text.
#pragma once

#include <string>

#include "marvel/sim/world/scene.hpp"

namespace marvel::sim::world {

struct PlanOptions {
  /// Whose furniture to draw: 0 = the base scene, n = visit n (1-based; clamped to the range).
  int visit = 0;
  /// Draw every visit's robot pose (numbered arrows); the chosen visit's pose is highlighted.
  bool show_all_poses = true;
  double pixels_per_ft = 30.0;
  bool labels = true;  ///< Object ids next to the furniture.
};

/// The plan as a self-contained SVG document (x east, y north: north is up). Furniture is
/// shaded by mobility (fixed/large darker, small lighter, ephemeral dashed).
[[nodiscard]] std::string draw_plan_svg(const Scene& scene, const PlanOptions& options = {});

}  // namespace marvel::sim::world
