// The V4L2 stereo camera's state machine driven through FakeV4l2System: negotiation, DV
// timings, streaming, error frames, sequence gaps, pairing, stalls, EINTR, RAII, no allocation.
#include <catch2/catch.hpp>

#include <linux/videodev2.h>

#include <cerrno>
#include <cstdint>
#include <memory>
#include <vector>

#include "alloc_guard_catch.hpp"
#include "conformance/stereo_camera_conformance.hpp"
#include "fake_v4l2.hpp"
#include "marvel/drivers/v4l2/v4l2_stereo_camera.hpp"
#include "marvel/sim/sim_clock.hpp"

using namespace marvel;
using namespace marvel::drivers::v4l2;
using marvel::test::FakeNodeSpec;
using marvel::test::FakeNodeState;
using marvel::test::FakeV4l2System;

namespace {

constexpr std::uint64_t kPeriod = 33'333'333;
constexpr std::uint64_t kSecond = 1'000'000'000;

FakeNodeSpec node_spec(const char* path, const char* bus_info, std::uint8_t salt) {
  FakeNodeSpec spec;
  spec.path = path;
  spec.bus_info = bus_info;
  spec.salt = salt;
  return spec;
}

/// The thesis rig: 288x227 averaged 2x2 from the centre of a 640x480 YUYV capture.
V4l2CameraConfig thesis_config() {
  V4l2CameraConfig config;
  config.left = parse_selector("/dev/video0").value();
  config.right = parse_selector("/dev/video1").value();
  config.pixel_format = PixelFormat::yuyv;
  config.capture = {640, 480};
  config.processing = {288, 227};
  config.averaging = 2;
  config.frame_period_ns = kPeriod;
  config.stall_timeout_ns = kSecond;
  return config;
}

struct Bench {
  sim::SimClock clock{5 * kSecond};
  FakeV4l2System system{clock};
  FakeNodeState& left = system.add(node_spec("/dev/video0", "platform:fakecam-000", 0));
  FakeNodeState& right = system.add(node_spec("/dev/video1", "platform:fakecam-001", 100));

  std::unique_ptr<V4l2StereoCamera> open(const V4l2CameraConfig& config = thesis_config()) {
    auto camera = V4l2StereoCamera::open(config, system, clock);
    INFO((camera ? std::string() : camera.error().message));
    REQUIRE(camera.has_value());
    return std::move(*camera);
  }
};

struct Images {
  std::vector<std::uint8_t> l = std::vector<std::uint8_t>(288 * 227);
  std::vector<std::uint8_t> r = std::vector<std::uint8_t>(288 * 227);
  core::ImageU8 left() { return {l.data(), 288, 227, 288}; }
  core::ImageU8 right() { return {r.data(), 288, 227, 288}; }
};

/// Frame number of a fake node's frame taken at `timestamp_ns` (which V4L2's timeval keeps to
/// the microsecond, hence the rounding).
std::uint32_t frame_at(const FakeNodeState& node, std::uint64_t timestamp_ns) {
  const std::uint64_t since = timestamp_ns - node.stream_start_ns - node.spec.offset_ns;
  return static_cast<std::uint32_t>((since + node.spec.period_ns / 2) / node.spec.period_ns);
}

/// Whether `image` is the 2x2 average of the fake pattern of frame k at the centre of 640x480.
bool shows_frame(const std::vector<std::uint8_t>& image, std::uint32_t k, std::uint8_t salt) {
  const int x0 = (640 - 576) / 2;
  const int y0 = (480 - 454) / 2;
  for (int y = 0; y < 227; ++y) {
    for (int x = 0; x < 288; ++x) {
      int sum = 0;
      for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
          sum += test::pattern(x0 + 2 * x + dx, y0 + 2 * y + dy, k, salt);
        }
      }
      if (image[static_cast<std::size_t>(y * 288 + x)] != (sum + 2) / 4) return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE("V4l2StereoCamera on fake nodes conforms to hal::StereoCamera", "[v4l2]") {
  Bench bench;
  conformance::stereo_camera_suite(
      [&]() -> std::unique_ptr<hal::StereoCamera> { return bench.open(); });
}

TEST_CASE("open negotiates YUYV at the driver's pitch and maps every buffer", "[v4l2]") {
  Bench bench;
  bench.left.spec.row_padding = 64;
  auto camera = bench.open();
  const NodeInfo& left = camera->node(Side::left);
  CHECK(left.path == "/dev/video0");
  CHECK(left.driver == "fakecam");
  CHECK(left.card == "Fake camera");
  CHECK(left.bus_info == "platform:fakecam-000");
  CHECK(left.geometry.format == PixelFormat::yuyv);
  CHECK(left.geometry.capture == core::ImageSize{640, 480});
  CHECK(left.geometry.bytes_per_line == 640 * 2 + 64);
  CHECK(left.buffers == 4);
  CHECK_FALSE(left.dv_timings);
  CHECK(bench.left.set_format == V4L2_PIX_FMT_YUYV);
  CHECK(bench.left.maps == 4);
  CHECK(bench.right.maps == 4);
  CHECK(camera->image_size() == core::ImageSize{288, 227});
}

TEST_CASE("captured pairs are the averaged frames, left and right from their own nodes", "[v4l2]") {
  Bench bench;
  bench.left.spec.row_padding = 24;  // the pitch, not the width, steps the rows
  bench.right.spec.offset_ns = 5'000'000;
  auto camera = bench.open();
  REQUIRE(camera->start().has_value());
  Images images;
  for (int i = 0; i < 3; ++i) {
    const auto got = camera->capture(images.left(), images.right(), kSecond);
    REQUIRE(got.has_value());
    const std::uint32_t kl = frame_at(bench.left, got->left_timestamp_ns);
    const std::uint32_t kr = frame_at(bench.right, got->right_timestamp_ns);
    CHECK(kl == kr);
    CHECK(got->right_timestamp_ns - got->left_timestamp_ns == 5'000'000);
    CHECK(shows_frame(images.l, kl, 0));
    CHECK(shows_frame(images.r, kr, 100));
    CHECK(got->sequence == static_cast<std::uint32_t>(i));
  }
  CHECK(camera->detailed_counters().side[0].non_monotonic == 0);
}

TEST_CASE("a pair is taken after the capture call starts (fresh view after a move)", "[v4l2]") {
  Bench bench;
  auto camera = bench.open();
  REQUIRE(camera->start().has_value());
  Images images;
  REQUIRE(camera->capture(images.left(), images.right(), kSecond).has_value());
  bench.clock.advance_ns(3 * kSecond);  // the turntable turns; buffers fill with old frames
  const std::uint64_t call_ns = bench.clock.now_ns();
  const auto got = camera->capture(images.left(), images.right(), kSecond);
  REQUIRE(got.has_value());
  CHECK(got->left_timestamp_ns >= call_ns);
  CHECK(got->right_timestamp_ns >= call_ns);
  CHECK(camera->detailed_counters().side[0].stale > 0);
  CHECK(camera->detailed_counters().side[0].stalls == 0);  // frames were waiting: no stall
  // Frames skipped while every buffer was full are not faults: nothing counts as dropped.
  CHECK(camera->detailed_counters().side[0].idle_gaps > 0);
  CHECK(camera->detailed_counters().side[0].sequence_gaps == 0);
  CHECK(got->dropped_before == 0);
  CHECK(camera->counters().dropped_frames == 0);
}

TEST_CASE("frames flagged V4L2_BUF_FLAG_ERROR are counted, requeued and skipped", "[v4l2]") {
  Bench bench;
  bench.left.error_frames = {0, 1, 2};
  auto camera = bench.open();
  REQUIRE(camera->start().has_value());
  Images images;
  const auto got = camera->capture(images.left(), images.right(), kSecond);
  REQUIRE(got.has_value());
  CHECK(frame_at(bench.left, got->left_timestamp_ns) == 3);
  const V4l2Counters& c = camera->detailed_counters();
  CHECK(c.side[0].error_frames == 3);
  CHECK(c.pairs.error_frames == 3);
  CHECK(c.pairs.dropped_frames >= 3);
  CHECK(got->dropped_before >= 3);
  // The streams keep running on the requeued buffers.
  for (int i = 0; i < 10; ++i) REQUIRE(camera->capture(images.left(), images.right(), kSecond));
}

TEST_CASE("sequence gaps count as dropped frames and unpaired partners are dropped", "[v4l2]") {
  Bench bench;
  bench.left.lost_frames = {2, 3, 4};
  auto camera = bench.open();
  REQUIRE(camera->start().has_value());
  Images images;
  std::uint32_t reported = 0;
  for (int i = 0; i < 4; ++i) {
    const auto got = camera->capture(images.left(), images.right(), kSecond);
    REQUIRE(got.has_value());
    CHECK(frame_at(bench.left, got->left_timestamp_ns) ==
          frame_at(bench.right, got->right_timestamp_ns));
    reported += got->dropped_before;
  }
  const V4l2Counters& c = camera->detailed_counters();
  CHECK(c.side[0].sequence_gaps == 3);
  CHECK(c.side[1].unpaired == 3);  // right frames 2, 3, 4 had no left partner
  CHECK(reported == 3);
  CHECK(c.pairs.dropped_frames == 6);
}

TEST_CASE("cameras out of step by more than half a period never pair", "[v4l2]") {
  Bench bench;
  bench.right.spec.period_ns = kPeriod * 3;  // a slower camera drifts out of step
  auto camera = bench.open();
  REQUIRE(camera->start().has_value());
  Images images;
  for (int i = 0; i < 3; ++i) {
    const auto got = camera->capture(images.left(), images.right(), kSecond);
    REQUIRE(got.has_value());
    const std::uint64_t d = got->left_timestamp_ns > got->right_timestamp_ns
                                ? got->left_timestamp_ns - got->right_timestamp_ns
                                : got->right_timestamp_ns - got->left_timestamp_ns;
    CHECK(d <= kPeriod / 2);
  }
  CHECK(camera->detailed_counters().side[0].unpaired > 0);
}

TEST_CASE("a stalled camera is reported by the watchdog with its side", "[v4l2]") {
  Bench bench;
  auto camera = bench.open();
  REQUIRE(camera->start().has_value());
  Images images;
  REQUIRE(camera->capture(images.left(), images.right(), kSecond).has_value());
  bench.right.stall_at_ns = bench.clock.now_ns();
  const std::uint64_t before = bench.clock.now_ns();
  const auto got = camera->capture(images.left(), images.right(), 10 * kSecond);
  REQUIRE_FALSE(got.has_value());
  CHECK(got.error() == hal::Error::fault);
  REQUIRE(camera->stalled().has_value());
  CHECK(*camera->stalled() == Side::right);
  const std::uint64_t waited = bench.clock.now_ns() - before;
  CHECK(waited >= kSecond - kPeriod);  // the stall timeout, counted from the last right frame
  CHECK(waited < 2 * kSecond);
  CHECK(camera->detailed_counters().side[1].stalls == 1);
  CHECK(camera->counters().timeouts == 1);
}

TEST_CASE("capture times out when no pair arrives within its timeout", "[v4l2]") {
  Bench bench;
  auto camera = bench.open();
  REQUIRE(camera->start().has_value());
  bench.left.stall_at_ns = 0;
  bench.right.stall_at_ns = 0;
  Images images;
  const std::uint64_t before = bench.clock.now_ns();
  const auto got = camera->capture(images.left(), images.right(), 100'000'000);
  REQUIRE_FALSE(got.has_value());
  CHECK(got.error() == hal::Error::timeout);
  CHECK(bench.clock.now_ns() - before >= 100'000'000);
  CHECK(camera->counters().timeouts == 1);
}

TEST_CASE("EINTR from poll and VIDIOC_DQBUF is retried and counted", "[v4l2]") {
  Bench bench;
  bench.left.spec.offset_ns = 1'000'000;  // no frame at STREAMON: capture must poll
  bench.right.spec.offset_ns = 1'000'000;
  auto camera = bench.open();
  REQUIRE(camera->start().has_value());
  bench.system.eintr_poll = 3;
  bench.left.eintr_dqbuf = 2;
  Images images;
  REQUIRE(camera->capture(images.left(), images.right(), kSecond).has_value());
  CHECK(camera->detailed_counters().side[0].interrupted == 5);
}

TEST_CASE("buffers without monotonic timestamps are stamped at dequeue", "[v4l2]") {
  Bench bench;
  bench.left.spec.monotonic = false;
  auto camera = bench.open();
  REQUIRE(camera->start().has_value());
  Images images;
  REQUIRE(camera->capture(images.left(), images.right(), kSecond).has_value());
  CHECK(camera->detailed_counters().side[0].non_monotonic >= 1);
  CHECK(camera->detailed_counters().side[1].non_monotonic == 0);
}

TEST_CASE("an HDMI input's DV timings are queried and set, the capture takes their size",
          "[v4l2]") {
  Bench bench;
  bench.left.spec.dv_timings = true;
  bench.right.spec.dv_timings = true;
  bench.right.spec.dv_locked = false;  // no signal: the current timings are used
  auto camera = bench.open();
  CHECK(bench.left.dv_set);
  CHECK_FALSE(bench.right.dv_set);
  CHECK(camera->node(Side::left).dv_timings);
  CHECK(camera->node(Side::left).dv_timings_locked);
  CHECK_FALSE(camera->node(Side::right).dv_timings_locked);
  CHECK(camera->node(Side::left).geometry.capture == core::ImageSize{1280, 720});
  CHECK(camera->node(Side::left).geometry.crop_x == (1280 - 576) / 2);
  REQUIRE(camera->start().has_value());
  Images images;
  REQUIRE(camera->capture(images.left(), images.right(), kSecond).has_value());
}

TEST_CASE("nodes are found by driver and bus_info, skipping output nodes", "[v4l2]") {
  sim::SimClock clock{kSecond};
  FakeV4l2System system{clock};
  // vivid with n_devs=2, node_types=0x101: per instance a capture and an output node.
  for (int inst = 0; inst < 2; ++inst) {
    const std::string bus = "platform:vivid-00" + std::to_string(inst);
    FakeNodeSpec capture;
    capture.path = "/dev/video" + std::to_string(2 * inst + 1);  // output node listed first
    capture.driver = "vivid";
    capture.card = "vivid";
    capture.bus_info = bus;
    capture.salt = static_cast<std::uint8_t>(inst);
    FakeNodeSpec output = capture;
    output.path = "/dev/video" + std::to_string(2 * inst);
    output.device_caps = V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING;
    system.add(output);
    system.add(capture);
  }
  V4l2CameraConfig config = thesis_config();
  config.left = parse_selector("driver=vivid,bus_info=platform:vivid-000").value();
  config.right = parse_selector("driver=vivid,bus_info=platform:vivid-001").value();
  auto camera = V4l2StereoCamera::open(config, system, clock);
  INFO((camera ? std::string() : camera.error().message));
  REQUIRE(camera.has_value());
  CHECK((*camera)->node(Side::left).path == "/dev/video1");
  CHECK((*camera)->node(Side::right).path == "/dev/video3");

  SECTION("the same selector for both finds two different nodes or fails") {
    config.right = config.left;
    camera->reset();
    const auto again = V4l2StereoCamera::open(config, system, clock);
    REQUIRE_FALSE(again.has_value());
    CHECK(again.error().code == hal::Error::device_not_found);
    CHECK(again.error().side == Side::right);
    CHECK(again.error().message.find("driver=vivid,bus_info=platform:vivid-000") !=
          std::string::npos);
    CHECK(again.error().message.find("not a capture node") != std::string::npos);
  }
}

TEST_CASE("open errors name the node and what is wrong", "[v4l2]") {
  Bench bench;
  SECTION("missing node") {
    V4l2CameraConfig config = thesis_config();
    config.right = parse_selector("/dev/video7").value();
    const auto got = V4l2StereoCamera::open(config, bench.system, bench.clock);
    REQUIRE_FALSE(got.has_value());
    CHECK(got.error().code == hal::Error::device_not_found);
    CHECK(got.error().side == Side::right);
    CHECK(got.error().message.find("/dev/video7") != std::string::npos);
  }
  SECTION("not a capture device") {
    bench.left.spec.device_caps = V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING;
    const auto got = V4l2StereoCamera::open(thesis_config(), bench.system, bench.clock);
    REQUIRE_FALSE(got.has_value());
    CHECK(got.error().code == hal::Error::not_supported);
    CHECK(got.error().message.find("no video capture capability") != std::string::npos);
  }
  SECTION("no streaming I/O") {
    bench.left.spec.device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_READWRITE;
    const auto got = V4l2StereoCamera::open(thesis_config(), bench.system, bench.clock);
    REQUIRE_FALSE(got.has_value());
    CHECK(got.error().message.find("no streaming") != std::string::npos);
  }
  SECTION("QUERYCAP fails") {
    bench.right.fail_querycap = -ENOTTY;
    const auto got = V4l2StereoCamera::open(thesis_config(), bench.system, bench.clock);
    REQUIRE_FALSE(got.has_value());
    CHECK(got.error().side == Side::right);
    CHECK(got.error().message.find("VIDIOC_QUERYCAP") != std::string::npos);
  }
  SECTION("no convertible format") {
    bench.left.spec.formats = {V4L2_PIX_FMT_MJPEG};
    const auto got = V4l2StereoCamera::open(thesis_config(), bench.system, bench.clock);
    REQUIRE_FALSE(got.has_value());
    CHECK(got.error().code == hal::Error::not_supported);
    CHECK(got.error().message.find("MJPG") != std::string::npos);
  }
  SECTION("capture smaller than the averaged region") {
    bench.left.spec.max_size = {320, 240};
    const auto got = V4l2StereoCamera::open(thesis_config(), bench.system, bench.clock);
    REQUIRE_FALSE(got.has_value());
    CHECK(got.error().message.find("smaller than processing 288x227") != std::string::npos);
  }
  SECTION("too few buffers") {
    bench.left.spec.max_buffers = 1;
    const auto got = V4l2StereoCamera::open(thesis_config(), bench.system, bench.clock);
    REQUIRE_FALSE(got.has_value());
    CHECK(got.error().code == hal::Error::no_space);
  }
  // A failed open releases what it took.
  CHECK(bench.left.unmaps == bench.left.maps);
}

TEST_CASE("GREY is used when offered and asked for", "[v4l2]") {
  Bench bench;
  bench.left.spec.formats = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_GREY};
  V4l2CameraConfig config = thesis_config();
  config.pixel_format = PixelFormat::grey;
  auto camera = bench.open(config);
  CHECK(camera->node(Side::left).geometry.format == PixelFormat::grey);
  CHECK(camera->node(Side::right).geometry.format == PixelFormat::yuyv);  // the fallback
  REQUIRE(camera->start().has_value());
  Images images;
  const auto got = camera->capture(images.left(), images.right(), kSecond);
  REQUIRE(got.has_value());
  CHECK(shows_frame(images.l, frame_at(bench.left, got->left_timestamp_ns), 0));
}

TEST_CASE("capture allocates nothing after start", "[v4l2]") {
  Bench bench;
  bench.left.error_frames = {3};
  bench.right.lost_frames = {5};
  auto camera = bench.open();
  REQUIRE(camera->start().has_value());
  Images images;
  core::ImageU8 l = images.left();
  core::ImageU8 r = images.right();
  int delivered = 0;
  MARVEL_REQUIRE_NO_ALLOCATIONS({
    for (int i = 0; i < 20; ++i) {
      if (camera->capture(l, r, kSecond)) ++delivered;
    }
  });
  CHECK(delivered == 20);
}

TEST_CASE("stop and destruction stream off, unmap and free the buffers", "[v4l2]") {
  Bench bench;
  {
    auto camera = bench.open();
    REQUIRE(camera->start().has_value());
    CHECK(bench.left.streamons == 1);
    REQUIRE(camera->stop().has_value());
    CHECK(bench.left.streamoffs == 1);
    REQUIRE(camera->start().has_value());  // restart works
    Images images;
    REQUIRE(camera->capture(images.left(), images.right(), kSecond).has_value());
  }
  for (const FakeNodeState* node : {&bench.left, &bench.right}) {
    CHECK(node->streamoffs == 2);
    CHECK(node->unmaps == node->maps);
    CHECK(node->reqbufs_zero == 1);
    CHECK(node->buffers.empty());
  }
}
