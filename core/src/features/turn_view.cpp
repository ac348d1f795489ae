// One view's left-image edges and zero-crossing profile for the robot-turning rotation (2.3.5).
#include "marvel/core/features/view_assembly.hpp"
#include "marvel/core/stereo/edges.hpp"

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

Result<std::uint32_t> build_weak_profile(ConstImageU8 left, const stereo::EdgeParams& edges,
                                         const BareViewParams& params,
                                         const stereo::StereoWorkspaceView& stereo,
                                         const StereoRig& rig, const ProfileParams& profile_params,
                                         Bounded<EdgePoint>& points,
                                         Bounded<stereo::EdgeContour>& contours,
                                         ViewProfile& out) noexcept {
  stereo::EdgeParams weak = edges;
  weak.min_contrast = params.min_contrast;
  weak.vertical_shift_px = 0.0f;  // the left image as it is, as the matcher filters it
  if (auto ok = stereo::EdgeDetector::validate(weak); !ok) return std::unexpected(ok.error());
  const stereo::EdgeDetector detector(weak);
  std::uint32_t voted = 0;
  for (std::uint32_t s = 0; s < weak.scale_count; ++s) {
    points.reset();
    contours.reset();
    auto found = detector.run(left, s, stereo.edge, stereo.right_maps, &points, &contours);
    if (!found) return std::unexpected(found.error());
    auto added = s == 0 ? build_view_profile(points.items(), rig, profile_params, out)
                        : add_to_view_profile(points.items(), rig, profile_params, out);
    if (!added) return std::unexpected(added.error());
    voted += *added;
  }
  return voted;
}

}  // namespace marvel::core::features
