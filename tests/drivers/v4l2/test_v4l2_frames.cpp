// Unit tests of the V4L2 camera's pure parts: selectors, formats, geometry, grey conversion,
// pairing by timestamp, sequence gaps and the stall watchdog. No kernel involved.
#include <catch2/catch.hpp>

#include <linux/videodev2.h>

#include <array>
#include <cstdint>
#include <vector>

#include "marvel/drivers/v4l2/v4l2_config.hpp"
#include "marvel/drivers/v4l2/v4l2_frames.hpp"

using namespace marvel;
using namespace marvel::drivers::v4l2;

TEST_CASE("selectors: a node path or driver/card/bus_info terms", "[v4l2]") {
  const auto path = parse_selector("/dev/video2");
  REQUIRE(path.has_value());
  CHECK(path->by_path());
  CHECK(path->path == "/dev/video2");

  const auto vivid = parse_selector("driver=vivid,bus_info=platform:vivid-001");
  REQUIRE(vivid.has_value());
  CHECK_FALSE(vivid->by_path());
  CHECK(vivid->driver == "vivid");
  CHECK(vivid->bus_info == "platform:vivid-001");
  CHECK(vivid->card.empty());
  CHECK(vivid->matches("vivid", "vivid", "platform:vivid-001"));
  CHECK_FALSE(vivid->matches("vivid", "vivid", "platform:vivid-000"));
  CHECK_FALSE(vivid->matches("uvcvideo", "vivid", "platform:vivid-001"));
  CHECK(vivid->to_string() == "driver=vivid,bus_info=platform:vivid-001");

  CHECK(parse_selector("card=USB Camera").value().card == "USB Camera");
  for (const char* bad : {"", "video0", "name=x", "driver=", "driver=a,driver=b", "driver=a,"}) {
    INFO(bad);
    const auto got = parse_selector(bad);
    REQUIRE_FALSE(got.has_value());
    CHECK_FALSE(got.error().empty());
  }
}

TEST_CASE("pixel formats: GREY preferred, YUYV fallback, others refused", "[v4l2]") {
  CHECK(parse_pixel_format("GREY").value() == PixelFormat::grey);
  CHECK(parse_pixel_format("YUYV").value() == PixelFormat::yuyv);
  CHECK_FALSE(parse_pixel_format("MJPG").has_value());
  CHECK(fourcc(PixelFormat::yuyv) == V4L2_PIX_FMT_YUYV);
  CHECK(fourcc_text(V4L2_PIX_FMT_MJPEG) == "MJPG");
  const std::array<std::uint32_t, 3> offered{V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_YUYV,
                                             V4L2_PIX_FMT_RGB24};
  CHECK(choose_format(PixelFormat::grey, offered) == PixelFormat::yuyv);
  CHECK(choose_format(PixelFormat::yuyv, offered) == PixelFormat::yuyv);
  const std::array<std::uint32_t, 2> both{V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_GREY};
  CHECK(choose_format(PixelFormat::grey, both) == PixelFormat::grey);
  const std::array<std::uint32_t, 1> mjpeg{V4L2_PIX_FMT_MJPEG};
  CHECK_FALSE(choose_format(PixelFormat::grey, mjpeg).has_value());
}

TEST_CASE("geometry: the centre region of processing x averaging, the driver's pitch", "[v4l2]") {
  // The thesis: 576x454 averaged 2x2 to 288x227, captured inside vivid's 1280x720 HDMI frame.
  const auto g = plan_geometry(PixelFormat::yuyv, {1280, 720}, 2560 + 64, {288, 227}, 2);
  REQUIRE(g.has_value());
  CHECK(g->crop_x == (1280 - 576) / 2);
  CHECK(g->crop_y == (720 - 454) / 2);
  CHECK(g->bytes_per_line == 2624);
  CHECK(g->required_bytes() ==
        static_cast<std::size_t>(g->crop_y + 453) * 2624 + (g->crop_x + 576) * 2);
  // bytesperline 0 means packed.
  CHECK(plan_geometry(PixelFormat::grey, {576, 454}, 0, {288, 227}, 2)->bytes_per_line == 576);
  // YUYV crops start on a macropixel.
  CHECK(plan_geometry(PixelFormat::yuyv, {579, 454}, 0, {288, 227}, 2)->crop_x % 2 == 0);
  // Too small, pitch too small.
  const auto small = plan_geometry(PixelFormat::grey, {575, 454}, 0, {288, 227}, 2);
  REQUIRE_FALSE(small.has_value());
  CHECK(small.error().find("smaller than processing 288x227") != std::string::npos);
  CHECK_FALSE(plan_geometry(PixelFormat::yuyv, {640, 480}, 1000, {320, 240}, 2).has_value());
  CHECK_FALSE(plan_geometry(PixelFormat::grey, {0, 480}, 0, {320, 240}, 1).has_value());
}

namespace {

/// A frame of `format` with padded rows whose luma at (x, y) is f(x, y).
template <class F>
std::vector<std::uint8_t> make_frame(PixelFormat format, core::ImageSize size, std::uint32_t bpl,
                                     F f) {
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(bpl) * size.height, 0xEE);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      if (format == PixelFormat::yuyv) {
        frame[static_cast<std::size_t>(y) * bpl + 2 * static_cast<std::size_t>(x)] = f(x, y);
        frame[static_cast<std::size_t>(y) * bpl + 2 * static_cast<std::size_t>(x) + 1] = 0x80;
      } else {
        frame[static_cast<std::size_t>(y) * bpl + static_cast<std::size_t>(x)] = f(x, y);
      }
    }
  }
  return frame;
}

}  // namespace

TEST_CASE("conversion: YUYV luma with stride, NxN averaging with rounding", "[v4l2]") {
  const auto luma = [](int x, int y) { return static_cast<std::uint8_t>((x * 7 + y * 13) % 251); };
  for (const PixelFormat format : {PixelFormat::grey, PixelFormat::yuyv}) {
    for (const int n : {1, 2, 3}) {
      DYNAMIC_SECTION(to_string(format) << " averaging " << n) {
        const core::ImageSize capture{50, 31};
        const core::ImageSize processing{12, 7};
        const std::uint32_t bpl =
            static_cast<std::uint32_t>(capture.width * bytes_per_pixel(format)) + 10;
        const auto g = plan_geometry(format, capture, bpl, processing, n);
        REQUIRE(g.has_value());
        const auto frame = make_frame(format, capture, bpl, luma);
        REQUIRE(frame.size() >= g->required_bytes());
        std::vector<std::uint8_t> out(processing.pixels(), 0);
        convert_to_grey(frame, *g,
                        {out.data(), processing.width, processing.height, processing.width});
        for (int y = 0; y < processing.height; ++y) {
          for (int x = 0; x < processing.width; ++x) {
            int sum = 0;
            for (int dy = 0; dy < n; ++dy) {
              for (int dx = 0; dx < n; ++dx)
                sum += luma(g->crop_x + x * n + dx, g->crop_y + y * n + dy);
            }
            const int expected = (sum + n * n / 2) / (n * n);
            INFO("x " << x << " y " << y);
            REQUIRE(out[static_cast<std::size_t>(y * processing.width + x)] == expected);
          }
        }
      }
    }
  }
}

TEST_CASE("conversion: the thesis 2x2 average of a 576x454 frame", "[v4l2]") {
  // Four pixels 10, 20, 30, 41 average to 25.25 -> 25; 10, 11, 10, 11 -> 10.5 -> 11 (rounded).
  const core::ImageSize capture{576, 454};
  const auto g = plan_geometry(PixelFormat::grey, capture, 0, {288, 227}, 2);
  REQUIRE(g.has_value());
  std::vector<std::uint8_t> frame(capture.pixels(), 0);
  frame[0] = 10;
  frame[1] = 20;
  frame[576] = 30;
  frame[577] = 41;
  frame[2] = 10;
  frame[3] = 11;
  frame[578] = 10;
  frame[579] = 11;
  std::vector<std::uint8_t> out(288 * 227, 99);
  convert_to_grey(frame, *g, {out.data(), 288, 227, 288});
  CHECK(out[0] == 25);
  CHECK(out[1] == 11);
  CHECK(out[2] == 0);
}

TEST_CASE("sequence gaps: missing frames counted, wrap-around handled", "[v4l2]") {
  SequenceGapCounter gaps;
  CHECK(gaps.observe(10) == 0);  // first seen
  CHECK(gaps.observe(11) == 0);
  CHECK(gaps.observe(14) == 2);
  CHECK(gaps.observe(14) == 0);  // repeat
  CHECK(gaps.reordered() == 1);
  CHECK(gaps.observe(0xFFFF'FFFFu - 0) == 0);  // a step far back counts as reordered
  CHECK(gaps.reordered() == 2);
  CHECK(gaps.total_missing() == 2);
  SequenceGapCounter wrap;
  (void)wrap.observe(0xFFFF'FFFEu);
  CHECK(wrap.observe(1) == 2);  // ...FE, (FF, 0 missing), 1
}

namespace {

struct Released {
  Side side;
  std::uint32_t buffer;
};

}  // namespace

TEST_CASE("pairing: nearest timestamps within half a period, the rest released", "[v4l2]") {
  constexpr std::uint64_t kPeriod = 100;
  FramePairer pairer(kPeriod / 2);
  std::vector<Released> released;
  const auto release = [&](Side side, const PendingFrame& f) {
    released.push_back({side, f.buffer});
  };

  SECTION("in-step streams pair one to one") {
    pairer.push(Side::left, {1000, 0, 0});
    CHECK_FALSE(pairer.match(release).has_value());  // the right frame may still come
    pairer.push(Side::right, {1010, 0, 5});
    const auto pair = pairer.match(release);
    REQUIRE(pair.has_value());
    CHECK(pair->left.buffer == 0);
    CHECK(pair->right.buffer == 5);
    CHECK(released.empty());
    CHECK(pairer.held(Side::left) == 0);
  }
  SECTION("a frame the other stream has passed is released as unpaired") {
    pairer.push(Side::left, {1000, 0, 0});  // its right frame was lost
    pairer.push(Side::left, {1100, 1, 1});
    pairer.push(Side::right, {1105, 1, 7});
    const auto pair = pairer.match(release);
    REQUIRE(pair.has_value());
    CHECK(pair->left.buffer == 1);
    CHECK(pair->right.buffer == 7);
    REQUIRE(released.size() == 1);
    CHECK(released[0].side == Side::left);
    CHECK(released[0].buffer == 0);
  }
  SECTION("the nearest of two candidates wins") {
    pairer.push(Side::left, {1000, 0, 0});
    pairer.push(Side::right, {960, 0, 3});   // 40 away
    pairer.push(Side::right, {1010, 1, 4});  // 10 away
    const auto pair = pairer.match(release);
    REQUIRE(pair.has_value());
    CHECK(pair->right.buffer == 4);
    REQUIRE(released.size() == 1);
    CHECK(released[0].buffer == 3);
  }
  SECTION("more than half a period apart never pairs") {
    pairer.push(Side::left, {1000, 0, 0});
    pairer.push(Side::right, {1051, 0, 1});
    CHECK_FALSE(pairer.match(release).has_value());
    REQUIRE(released.size() == 1);
    CHECK(released[0].side == Side::left);
    CHECK(pairer.held(Side::right) == 1);  // may pair with the next left frame
  }
  SECTION("a full side evicts its oldest frame") {
    for (std::uint32_t i = 0; i < FramePairer::kCapacity; ++i) {
      CHECK_FALSE(pairer.push(Side::left, {1000 + i * kPeriod, i, i}).has_value());
    }
    const auto evicted = pairer.push(Side::left, {5000, 9, 9});
    REQUIRE(evicted.has_value());
    CHECK(evicted->buffer == 0);
    CHECK(pairer.held(Side::left) == FramePairer::kCapacity);
    pairer.clear(release);
    CHECK(released.size() == FramePairer::kCapacity);
    CHECK(pairer.held(Side::left) == 0);
  }
}

TEST_CASE("watchdog: a camera silent longer than the timeout is reported", "[v4l2]") {
  StallWatchdog watchdog(1000);
  watchdog.arm(0);
  CHECK_FALSE(watchdog.stalled(1000).has_value());
  watchdog.feed(Side::left, 900);
  CHECK(watchdog.stalled(1001) == Side::right);
  watchdog.feed(Side::right, 1001);
  CHECK_FALSE(watchdog.stalled(1500).has_value());
  CHECK(watchdog.next_deadline_ns() == 1901);
  CHECK(watchdog.stalled(1901) == Side::left);
}
