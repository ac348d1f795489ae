// One world camera on vivid: frames written to its HDMI output node loop back to its capture node.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "v4l2_stream.hpp"

namespace marvel::hil {

/// Where one world camera lives and what it streams.
struct LoopbackCameraConfig {
  std::string capture_node;  ///< e.g. /dev/video0 (the node the firmware captures from)
  std::string output_node;   ///< e.g. /dev/video1 (the node the bench writes frames into)
  std::uint32_t width = 640;
  std::uint32_t height = 480;
  std::uint32_t fourcc = V4L2_PIX_FMT_YUYV;  ///< V4L2_PIX_FMT_YUYV or V4L2_PIX_FMT_GREY.
  double frames_per_s = 60.0;  ///< The standard timings of the size nearest this rate are used.
};

/// Configures a vivid capture/output pair for loop-back (same DV timings and pixel format on
/// both, loop_video on, no OSD text) and keeps the output streaming the latest frame from a
/// thread of its own. The capture node is left unstreamed for the firmware; the bench keeps a
/// handle on it for the error-injection controls.
class LoopbackCamera {
 public:
  static BenchResult<std::unique_ptr<LoopbackCamera>> open(const LoopbackCameraConfig& config);
  ~LoopbackCamera();
  LoopbackCamera(const LoopbackCamera&) = delete;
  LoopbackCamera& operator=(const LoopbackCamera&) = delete;

  /// Frame size in bytes (bytes_per_line * height).
  [[nodiscard]] std::uint32_t frame_bytes() const noexcept;
  [[nodiscard]] const FrameFormat& format() const noexcept { return output_.format(); }
  /// Replaces the frame the output shows; returns its version number.
  std::uint64_t show(std::vector<std::uint8_t> yuyv);
  /// Waits until every output buffer holds frame `version`, so that any capture from now on
  /// loops that frame back. False on timeout.
  bool wait_shown(std::uint64_t version, int timeout_ms);
  /// Sets a control of the capture node (vivid's loop-back and drop controls).
  BenchResult<void> set_capture_control(const std::string& name, std::int32_t value);
  /// Asks for the next capture frame to come with V4L2_BUF_FLAG_ERROR. vivid's capture and
  /// output threads share one request flag and each clears it at its own frame tick, so a press
  /// at a random moment goes to the output about as often as the output tick precedes the
  /// capture tick (nearly always when the two streams started close together). The streaming
  /// thread therefore presses right after an output tick has returned a buffer: the next tick
  /// to run is the capture's. A press can still be lost if the capture tick falls within the
  /// press's own latency; callers check for the flag and ask again.
  void request_capture_error() noexcept { error_requests_.fetch_add(1); }
  [[nodiscard]] const std::string& card() const noexcept { return output_.card(); }
  /// First output error of the streaming thread, if any.
  [[nodiscard]] std::string thread_error() const;

 private:
  LoopbackCamera(V4l2Stream capture, V4l2Stream output);
  void run();

  V4l2Stream capture_;
  V4l2Stream output_;
  mutable std::mutex mutex_;
  std::vector<std::uint8_t> frame_;
  std::uint64_t version_ = 0;
  std::vector<std::uint64_t> buffer_version_;
  std::string thread_error_;
  std::atomic<bool> stop_{false};
  std::atomic<int> error_requests_{0};
  std::thread thread_;
};

/// A frame in `frame`'s format (YUYV or GREY) whose luma is `grey` (row-major, grey_width x
/// grey_height), each grey pixel repeated over a `scale` x `scale` block placed at (`left`,
/// `top`); YUYV chroma 128, luma outside the image `fill`. The inverse of a driver's crop and
/// block averaging: averaging the blocks gives `grey` back exactly.
std::vector<std::uint8_t> frame_from_grey(const std::uint8_t* grey, std::uint32_t grey_width,
                                          std::uint32_t grey_height, std::uint32_t scale,
                                          const FrameFormat& frame, std::uint32_t left,
                                          std::uint32_t top, std::uint8_t fill);

/// The capture and output node of one vivid instance: the capture node `selector` names (a
/// path, or driver=/card=/bus_info= terms as in board files) and the output node with the same
/// bus_info.
struct LoopbackNodes {
  std::string capture;
  std::string output;
  std::string bus_info;
};
BenchResult<LoopbackNodes> find_loopback_nodes(const std::string& selector);

}  // namespace marvel::hil
