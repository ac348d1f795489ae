// One view's left-image edges and zero-crossing profile for the robot-turning rotation (2.3.5).
#include "marvel/core/features/view_assembly.hpp"

namespace marvel::core::features {

Result<ImageEdgeStats> build_turn_view(const stereo::StereoWorkspaceView& stereo,
                                       std::size_t scales, const StereoRig& rig,
                                       const ImageEdgeParams& edge_params,
                                       const ProfileParams& profile_params,
                                       VerticalEdgeScratch scratch, Bounded<ImageEdge>& edges,
                                       ViewProfile& profile) noexcept {
  if (scales > stereo.point_counts.size() || scales > stereo.contour_counts.size()) {
    return std::unexpected(Error::invalid_argument);
  }
  const auto points = [&stereo](std::size_t s) {
    return std::span<const EdgePoint>(stereo.points[s]).first(stereo.point_counts[s]);
  };
  edges.reset();
  ImageEdgeStats stats;
  if (scales > 0) {
    const std::size_t finest = scales - 1;
    auto found = extract_image_edges(
        points(finest),
        std::span<const stereo::EdgeContour>(stereo.contours[finest])
            .first(stereo.contour_counts[finest]),
        std::span<const float>(stereo.disparities[finest]).first(stereo.point_counts[finest]), rig,
        edge_params, scratch, edges);
    if (!found) return std::unexpected(found.error());
    stats = *found;
  }
  if (auto built = build_view_profile(scales > 0 ? points(0) : std::span<const EdgePoint>{}, rig,
                                      profile_params, profile);
      !built) {
    return std::unexpected(built.error());
  }
  for (std::size_t s = 1; s < scales; ++s) {
    if (auto more = add_to_view_profile(points(s), rig, profile_params, profile); !more) {
      return std::unexpected(more.error());
    }
  }
  return stats;
}

}  // namespace marvel::core::features
