// FakeV4l2System: scripted video nodes behind the V4L2 camera's ioctl layer, on a simulated clock.
#pragma once

#include <cstdint>
#include <expected>
#include <memory>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "marvel/core/image.hpp"
#include "marvel/drivers/v4l2/v4l2_io.hpp"
#include "marvel/hal/clock.hpp"

namespace marvel::test {

/// What a fake node is and does. Frame k of a stream is captured at
/// STREAMON time + offset_ns + k * period_ns into the oldest queued buffer (lost, i.e. a
/// sequence gap, when none is queued); pixel luma is pattern(x, y, k, salt).
struct FakeNodeSpec {
  std::string path = "/dev/video0";
  std::string driver = "fakecam";
  std::string card = "Fake camera";
  std::string bus_info = "platform:fakecam-000";
  std::uint32_t device_caps = 0;       ///< 0: video capture + streaming.
  std::vector<std::uint32_t> formats;  ///< Empty: YUYV only.
  core::ImageSize max_size{640, 480};  ///< S_FMT clamps the request to this.
  std::uint32_t row_padding = 0;       ///< Extra bytes per line beyond width x bpp.
  bool dv_timings = false;             ///< The input has V4L2_IN_CAP_DV_TIMINGS.
  bool dv_locked = true;               ///< QUERY_DV_TIMINGS finds a signal.
  core::ImageSize dv_size{1280, 720};  ///< The DV timings' active size.
  std::uint64_t period_ns = 33'333'333;
  std::uint64_t offset_ns = 0;
  std::uint32_t max_buffers = 8;
  bool monotonic = true;  ///< Buffers carry V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC.
  std::uint8_t salt = 0;  ///< Makes the left and right patterns differ.
};

/// The luma of pixel (x, y) of frame `k`.
[[nodiscard]] constexpr std::uint8_t pattern(int x, int y, std::uint32_t k,
                                             std::uint8_t salt) noexcept {
  return static_cast<std::uint8_t>((x * 3 + y * 5 + static_cast<int>(k) * 7 + salt) & 0xFF);
}

/// State and fault switches of one fake node (shared by every open of its path).
struct FakeNodeState {
  FakeNodeSpec spec;
  // Fault injection.
  std::set<std::uint32_t> error_frames;    ///< Frames delivered with V4L2_BUF_FLAG_ERROR.
  std::set<std::uint32_t> lost_frames;     ///< Frames never captured (sequence gaps).
  std::uint64_t stall_at_ns = UINT64_MAX;  ///< No frame is captured at or after this time.
  int eintr_dqbuf = 0;                     ///< The next this-many DQBUFs fail with EINTR.
  int fail_querycap = 0;                   ///< QUERYCAP fails with this -errno (0: works).
  // Observations.
  int opens = 0;
  int streamons = 0;
  int streamoffs = 0;
  int maps = 0;
  int unmaps = 0;
  int reqbufs_zero = 0;
  bool dv_set = false;
  std::uint32_t set_width = 0;
  std::uint32_t set_height = 0;
  std::uint32_t set_format = 0;
  std::uint32_t bytes_per_line = 0;
  // Stream.
  bool streaming = false;
  std::uint64_t stream_start_ns = 0;
  std::uint32_t next_frame = 0;
  std::vector<std::vector<std::uint8_t>> buffers;
  std::vector<std::uint32_t> queued;  ///< Buffer indices, oldest first.
  struct Done {
    std::uint32_t index;
    std::uint32_t sequence;
    std::uint64_t timestamp_ns;
    bool error;
  };
  std::vector<Done> done;
};

class FakeV4l2System final : public drivers::v4l2::V4l2System {
 public:
  /// `clock`: a simulated clock (sim::SimClock, sim::devices::SimDeviceClock); poll() sleeps on
  /// it until the next frame is due.
  explicit FakeV4l2System(hal::Clock& clock) : clock_(clock) {}

  /// Adds a node; the reference stays valid for the system's life.
  FakeNodeState& add(FakeNodeSpec spec);

  std::expected<std::unique_ptr<drivers::v4l2::V4l2Node>, int> open(
      const std::string& path) override;
  std::vector<std::string> video_nodes() override;
  int poll(std::span<drivers::v4l2::V4l2Node* const> nodes, std::span<bool> ready,
           std::uint64_t timeout_ns) noexcept override;

  int eintr_poll = 0;  ///< The next this-many polls fail with EINTR.
  [[nodiscard]] hal::Clock& clock() noexcept { return clock_; }

  /// Captures every frame of `node` due at the clock's time.
  void advance(FakeNodeState& node) noexcept;

 private:
  hal::Clock& clock_;
  std::vector<std::unique_ptr<FakeNodeState>> nodes_;
};

}  // namespace marvel::test
