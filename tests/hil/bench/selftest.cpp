// Checks inside the HIL VM that the kernel drivers the bench stands on work: vivid loop-back and
// its error injection, a vcan0 round trip, and the gpio-sim chip through libgpiod and the tracer.
#include "selftest.hpp"

#include <gpiod.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "check_log.hpp"
#include "gpio_sim.hpp"
#include "loopback_camera.hpp"
#include "v4l2_stream.hpp"

namespace marvel::hil {
namespace {

CheckLog g_log;

void report(bool ok, const std::string& what) { g_log.check(ok, what); }

template <class T>
bool check(const BenchResult<T>& r, const std::string& what) {
  if (!r) {
    report(false, what + ": " + r.error());
  }
  return r.has_value();
}

// A frame no test pattern produces: a diagonal luma gradient with a per-camera marker band.
std::vector<std::uint8_t> gradient_frame(const FrameFormat& f, std::uint8_t marker) {
  std::vector<std::uint8_t> grey(static_cast<std::size_t>(f.width) * f.height);
  for (std::uint32_t y = 0; y < f.height; ++y) {
    for (std::uint32_t x = 0; x < f.width; ++x) {
      grey[static_cast<std::size_t>(y) * f.width + x] =
          y < 16 ? marker : static_cast<std::uint8_t>((x + 2 * y) % 251);
    }
  }
  return frame_from_grey(grey.data(), f.width, f.height, 1, f, 0, 0, 0);
}

void check_camera(const std::string& capture_node, const std::string& output_node,
                  std::uint8_t marker) {
  const std::string name = capture_node + " <- " + output_node;
  auto camera = LoopbackCamera::open({capture_node, output_node, 640, 480});
  if (!check(camera, name + ": loop-back set-up")) {
    return;
  }
  auto& cam = **camera;
  const auto frame = gradient_frame(cam.format(), marker);
  const auto version = cam.show(frame);
  report(cam.wait_shown(version, 5000), name + ": output streams the test frame");

  auto capture = V4l2Stream::open(capture_node, V4l2Stream::Direction::capture);
  if (!check(capture, name + ": open capture")) {
    return;
  }
  report(capture->driver() == "vivid",
         name + ": capture driver is '" + capture->driver() + "', card '" + capture->card() + "'");
  if (!check(capture->set_format(640, 480, V4L2_PIX_FMT_YUYV), name + ": capture format") ||
      !check(capture->start(4), name + ": capture start")) {
    return;
  }
  bool equal = false;
  int frames = 0;
  for (; frames < 30 && !equal; ++frames) {
    auto b = capture->dequeue(3000);
    if (!check(b, name + ": capture frame")) {
      return;
    }
    const auto data = capture->buffer(b->index);
    equal =
        b->bytes_used == frame.size() && std::memcmp(data.data(), frame.data(), frame.size()) == 0;
    (void)capture->queue(b->index, 0);
  }
  report(equal, name + ": the captured frame equals the written one (after " +
                    std::to_string(frames) + " frames)");

  // Error injection as the fault tests use it: the loop-back thread presses just after an
  // output tick (vivid's output tick would otherwise take the request about as often as not);
  // a press can still be lost to a capture tick within its latency, so ask again until one
  // arrives. The flagged frame is the next one the capture fills: at most the 4 queued ones.
  bool flagged = false;
  int presses = 0;
  for (; presses < 24 && !flagged; ++presses) {
    cam.request_capture_error();
    for (int i = 0; i < 5 && !flagged; ++i) {
      auto b = capture->dequeue(3000);
      if (!check(b, name + ": capture after error injection")) {
        return;
      }
      flagged = (b->flags & V4L2_BUF_FLAG_ERROR) != 0;
      (void)capture->queue(b->index, 0);
    }
  }
  report(flagged, name + ": an injected error arrives as V4L2_BUF_FLAG_ERROR (" +
                      std::to_string(presses) + " presses)");
  if (check(cam.set_capture_control("Percentage of Dropped Buffers", 100), name + ": drop all")) {
    // Buffers already filled may still come; after them nothing.
    int delivered = 0;
    while (capture->dequeue(1500).has_value() && delivered < 10) {
      ++delivered;
    }
    report(delivered < 10, name + ": with 100% dropped the camera stops delivering (" +
                               std::to_string(delivered) + " frames in flight)");
    (void)cam.set_capture_control("Percentage of Dropped Buffers", 0);
  }
  (void)capture->stop();
  report(cam.thread_error().empty(),
         name + ": output thread " +
             (cam.thread_error().empty() ? std::string("clean") : cam.thread_error()));
}

int can_socket(const char* ifname) {
  const int s = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) {
    return -1;
  }
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", ifname);
  if (::ioctl(s, SIOCGIFINDEX, &ifr) < 0) {
    ::close(s);
    return -1;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    ::close(s);
    return -1;
  }
  return s;
}

void check_can() {
  const int tx = can_socket("vcan0");
  const int rx = can_socket("vcan0");
  report(tx >= 0 && rx >= 0,
         std::string("vcan0: raw sockets bound") +
             (tx < 0 || rx < 0 ? std::string(": ") + std::strerror(errno) : ""));
  if (tx < 0 || rx < 0) {
    return;
  }
  can_frame out{};
  out.can_id = 0x141;
  out.len = 8;
  for (std::uint8_t i = 0; i < 8; ++i) {
    out.data[i] = static_cast<std::uint8_t>(0xa0 + i);
  }
  const bool sent = ::write(tx, &out, sizeof out) == static_cast<ssize_t>(sizeof out);
  report(sent, "vcan0: frame 0x141 sent");
  pollfd p{rx, POLLIN, 0};
  can_frame in{};
  const bool got =
      ::poll(&p, 1, 2000) == 1 && ::read(rx, &in, sizeof in) == static_cast<ssize_t>(sizeof in);
  report(got && in.can_id == out.can_id && in.len == 8 && std::memcmp(in.data, out.data, 8) == 0,
         "vcan0: the frame came back on a second socket");
  // The fault tests announce bus-off with an error frame; listeners with an error mask get it.
  can_err_mask_t mask = CAN_ERR_BUSOFF;
  ::setsockopt(rx, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask);
  can_frame err{};
  err.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  err.len = CAN_ERR_DLC;
  const bool err_sent = ::write(tx, &err, sizeof err) == static_cast<ssize_t>(sizeof err);
  can_frame err_in{};
  const bool err_got = err_sent && ::poll(&p, 1, 2000) == 1 &&
                       ::read(rx, &err_in, sizeof err_in) == static_cast<ssize_t>(sizeof err_in);
  report(err_got && (err_in.can_id & CAN_ERR_BUSOFF) != 0,
         "vcan0: an injected bus-off error frame reaches a listener");
  ::close(tx);
  ::close(rx);
}

void check_gpio() {
  auto chip = GpioSimChip::from_environment();
  if (!check(chip, "gpio-sim: chip")) {
    return;
  }
  gpiod_chip* c = gpiod_chip_open_by_name(chip->chip_name().c_str());
  report(c != nullptr, "gpio-sim: libgpiod opens " + chip->chip_name() +
                           (c != nullptr ? std::string(" '") + gpiod_chip_label(c) + "' with " +
                                               std::to_string(gpiod_chip_num_lines(c)) + " lines"
                                         : std::string()));
  if (c == nullptr) {
    return;
  }
  auto step = chip->offset("TT_STEP");
  auto home = chip->offset("TT_HOME");
  if (!check(step, "gpio-sim: TT_STEP") || !check(home, "gpio-sim: TT_HOME")) {
    gpiod_chip_close(c);
    return;
  }
  gpiod_line* step_line = gpiod_chip_find_line(c, "TT_STEP");
  gpiod_line* home_line = gpiod_chip_find_line(c, "TT_HOME");
  report(step_line != nullptr && gpiod_line_offset(step_line) == *step && home_line != nullptr &&
             gpiod_line_offset(home_line) == *home,
         "gpio-sim: lines found by name");
  if (step_line == nullptr || home_line == nullptr) {
    gpiod_chip_close(c);
    return;
  }
  auto trace = GpioTrace::start(*chip);
  check(trace, "gpio-sim: tracer");
  const bool requested = gpiod_line_request_output(step_line, "marvel-hil-bench", 0) == 0;
  report(requested, "gpio-sim: TT_STEP requested as output");
  bool follows = requested;
  constexpr int kPulses = 10;
  for (int i = 0; requested && i < kPulses; ++i) {
    gpiod_line_set_value(step_line, 1);
    follows = follows && chip->level(*step).value_or(-1) == 1;
    gpiod_line_set_value(step_line, 0);
    follows = follows && chip->level(*step).value_or(-1) == 0;
  }
  report(follows, "gpio-sim: the sysfs level follows every set of TT_STEP");
  if (trace) {
    int rising = 0;
    int last = 0;
    for (;;) {
      auto e = trace->next(500);
      if (!e || !e->has_value()) {
        break;
      }
      if ((*e)->offset == *step) {
        rising += ((*e)->value == 1 && last == 0) ? 1 : 0;
        last = (*e)->value;
      }
    }
    report(rising == kPulses, "gpio-sim: the tracer counted " + std::to_string(rising) + " of " +
                                  std::to_string(kPulses) + " step pulses");
  }
  const bool events = gpiod_line_request_both_edges_events(home_line, "marvel-hil-bench") == 0;
  report(events, "gpio-sim: TT_HOME requested for edge events");
  if (events) {
    (void)chip->pull(*home, true);
    timespec ts{2, 0};
    gpiod_line_event ev{};
    const bool rose = gpiod_line_event_wait(home_line, &ts) == 1 &&
                      gpiod_line_event_read(home_line, &ev) == 0 &&
                      ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE;
    const int high = gpiod_line_get_value(home_line);
    (void)chip->pull(*home, false);
    const bool fell = gpiod_line_event_wait(home_line, &ts) == 1 &&
                      gpiod_line_event_read(home_line, &ev) == 0 &&
                      ev.event_type == GPIOD_LINE_EVENT_FALLING_EDGE;
    const int low = gpiod_line_get_value(home_line);
    report(rose && fell && high == 1 && low == 0,
           "gpio-sim: pulling TT_HOME gives edges and levels the firmware reads");
  }
  gpiod_chip_close(c);
}

}  // namespace

int run_selftest() {
  check_camera("/dev/video0", "/dev/video1", 200);
  check_camera("/dev/video2", "/dev/video3", 60);
  check_can();
  check_gpio();
  std::printf("hil-bench: selftest %s (%d failed)\n", g_log.failures() == 0 ? "passed" : "FAILED",
              g_log.failures());
  return g_log.failures() == 0 ? 0 : 1;
}

}  // namespace marvel::hil
