// HAL interface: a synchronised stereo camera pair delivering grey images into caller buffers.
#pragma once

#include <cstdint>

#include "marvel/core/image.hpp"
#include "marvel/hal/error.hpp"

namespace marvel::hal {

/// Metadata of one captured stereo pair.
struct StereoFrameInfo {
  std::uint64_t left_timestamp_ns = 0;   ///< Monotonic capture time of the left image.
  std::uint64_t right_timestamp_ns = 0;  ///< Monotonic capture time of the right image.
  std::uint32_t sequence = 0;        ///< Pair number, +1 per delivered pair, from 0 after start().
  std::uint32_t dropped_before = 0;  ///< Pairs lost between the previous pair and this one.
};

/// Counters a camera keeps since start() (transient faults are counted, not fatal).
struct StereoCameraCounters {
  std::uint64_t pairs = 0;           ///< Pairs delivered.
  std::uint64_t dropped_frames = 0;  ///< Frames lost (sequence gaps, unpaired, error frames).
  std::uint64_t error_frames = 0;    ///< Frames the device flagged as corrupt.
  std::uint64_t timeouts = 0;        ///< capture() calls that timed out.
};

/// A pair of cameras in the horizontal epipolar geometry (thesis 2.3.1). Images are 8-bit grey
/// at the processing size the board sets (image_size()); a driver converts and averages as needed.
///
/// Threading: one thread uses a camera. Blocking: only capture() blocks, at most `timeout_ns`.
class StereoCamera {
 public:
  virtual ~StereoCamera() = default;

  /// Starts streaming. Errors: device_not_found, io_error, not_supported (format).
  virtual Result<void> start() = 0;
  /// Stops streaming; idempotent.
  virtual Result<void> stop() = 0;

  /// Size of the images capture() writes.
  [[nodiscard]] virtual core::ImageSize image_size() const noexcept = 0;

  /// Waits up to `timeout_ns` for the next synchronised pair and writes it into `left`/`right`,
  /// which must have image_size() (else invalid_argument). Errors: not_ready (not started),
  /// timeout, io_error, corrupt_data. On error the buffers' contents are unspecified.
  virtual Result<StereoFrameInfo> capture(core::ImageU8 left, core::ImageU8 right,
                                          std::uint64_t timeout_ns) = 0;

  [[nodiscard]] virtual StereoCameraCounters counters() const noexcept = 0;
};

}  // namespace marvel::hal
