// The static arena of one capacity profile: all storage the core's pipeline stages work in.
#pragma once

#include <cstddef>
#include <cstdint>

#include "marvel/core/capacity.hpp"
#include "marvel/core/image.hpp"

namespace marvel::core {

/// Image planes of one stereo pair at the profile's processing size.
template <const CapacityProfile& P>
struct StereoImages {
  ImageBuffer<std::uint8_t, P.max_image_width, P.max_image_height> left;
  ImageBuffer<std::uint8_t, P.max_image_width, P.max_image_height> right;
  /// Filter responses (one scale at a time) and a scratch plane for separable convolution.
  ImageBuffer<float, P.max_image_width, P.max_image_height> left_response;
  ImageBuffer<float, P.max_image_width, P.max_image_height> right_response;
  ImageBuffer<float, P.max_image_width, P.max_image_height> scratch;
};

/// All storage the core uses for profile P. The owner (firmware, a tool, a test) creates one
/// instance with static storage duration at boot; core stages receive spans and views into it
/// and never allocate. Later stages add their buffers here, sized by P.
template <const CapacityProfile& P>
struct CoreArena {
  static constexpr const CapacityProfile& kProfile = P;
  StereoImages<P> stereo;
};

/// Bytes of static storage the arena of profile P reserves.
template <const CapacityProfile& P>
inline constexpr std::size_t kArenaBytes = sizeof(CoreArena<P>);

}  // namespace marvel::core
