// Procedural surface textures (internal to marvel_world): albedo of a surface point.
#pragma once

#include <cstdint>

#include "marvel/sim/world/scene.hpp"

namespace marvel::sim::world::detail {

/// Albedo (grey level, may exceed 0..255 slightly) of `surface` at face coordinates (u_ft
/// along the face, v_ft up from the face's bottom edge) on a face face_w_ft x face_h_ft.
/// `seed` makes each object's texture different; the result depends on nothing else.
[[nodiscard]] double texture_albedo(const Surface& surface, double u_ft, double v_ft,
                                    double face_w_ft, double face_h_ft, std::uint64_t seed);

}  // namespace marvel::sim::world::detail
