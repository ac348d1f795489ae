// One world camera on vivid: frames written to its HDMI output node loop back to its capture node.
#include "loopback_camera.hpp"

#include <fcntl.h>
#include <linux/v4l2-dv-timings.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <utility>

#include "marvel/drivers/v4l2/v4l2_config.hpp"

namespace marvel::hil {

BenchResult<std::unique_ptr<LoopbackCamera>> LoopbackCamera::open(
    const LoopbackCameraConfig& config) {
  auto capture = V4l2Stream::open(config.capture_node, V4l2Stream::Direction::capture);
  if (!capture) {
    return std::unexpected(capture.error());
  }
  auto output = V4l2Stream::open(config.output_node, V4l2Stream::Direction::output);
  if (!output) {
    return std::unexpected(output.error());
  }
  // DV timings of a standard size (vivid checks custom timings against CVT/GTF), the frame
  // rate nearest the one asked for.
  v4l2_dv_timings timings{};
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"  // the kernel's timing macros
  const v4l2_dv_timings standard[] = {V4L2_DV_BT_CEA_640X480P59_94, V4L2_DV_BT_CEA_720X480P59_94,
                                      V4L2_DV_BT_CEA_1280X720P30,   V4L2_DV_BT_CEA_1280X720P60,
                                      V4L2_DV_BT_CEA_1920X1080P30,  V4L2_DV_BT_CEA_1920X1080P60};
#pragma GCC diagnostic pop
  bool found = false;
  double best = 0.0;
  for (const auto& t : standard) {
    if (t.bt.width != config.width || t.bt.height != config.height) {
      continue;
    }
    const double fps = static_cast<double>(t.bt.pixelclock) /
                       (static_cast<double>(V4L2_DV_BT_FRAME_WIDTH(&t.bt)) *
                        static_cast<double>(V4L2_DV_BT_FRAME_HEIGHT(&t.bt)));
    const double off = std::abs(fps - config.frames_per_s);
    if (!found || off < best) {
      timings = t;
      best = off;
      found = true;
    }
  }
  if (!found) {
    return std::unexpected(config.output_node + ": no standard DV timings of " +
                           std::to_string(config.width) + "x" + std::to_string(config.height) +
                           " (640x480, 720x480, 1280x720, 1920x1080)");
  }
  for (auto* s : {&*capture, &*output}) {
    if (auto r = s->select(0); !r) {
      return std::unexpected(r.error());
    }
    if (auto r = s->set_dv_timings(timings); !r) {
      return std::unexpected(r.error());
    }
  }
  auto out_format = output->set_format(config.width, config.height, config.fourcc);
  if (!out_format) {
    return std::unexpected(out_format.error());
  }
  if (out_format->width != config.width || out_format->height != config.height ||
      out_format->fourcc != config.fourcc) {
    return std::unexpected(
        config.output_node + ": output format became " + std::to_string(out_format->width) + "x" +
        std::to_string(out_format->height) + " " + fourcc_name(out_format->fourcc));
  }
  // The capture side's format is the firmware's to set; give it the matching default.
  if (auto r = capture->set_format(config.width, config.height, config.fourcc); !r) {
    return std::unexpected(r.error());
  }
  for (const auto& [name, value] : {std::pair<const char*, int>{"loop_video", 1},
                                    std::pair<const char*, int>{"osd_text_mode", 2}}) {
    if (auto r = capture->set_control(name, value); !r) {
      return std::unexpected(r.error());
    }
  }
  if (auto r = output->start(4); !r) {
    return std::unexpected(r.error());
  }
  std::unique_ptr<LoopbackCamera> camera(
      new LoopbackCamera(std::move(*capture), std::move(*output)));
  camera->frame_.assign(camera->frame_bytes(), 0);
  for (std::size_t i = 0; config.fourcc == V4L2_PIX_FMT_YUYV && i < camera->frame_.size(); i += 2) {
    camera->frame_[i + 1] = 128;
  }
  camera->thread_ = std::thread([c = camera.get()] { c->run(); });
  return camera;
}

LoopbackCamera::LoopbackCamera(V4l2Stream capture, V4l2Stream output)
    : capture_(std::move(capture)), output_(std::move(output)) {
  buffer_version_.assign(output_.buffer_count(), ~std::uint64_t{0});
}

LoopbackCamera::~LoopbackCamera() {
  stop_ = true;
  if (thread_.joinable()) {
    thread_.join();
  }
}

std::uint32_t LoopbackCamera::frame_bytes() const noexcept {
  return output_.format().bytes_per_line * output_.format().height;
}

std::uint64_t LoopbackCamera::show(std::vector<std::uint8_t> yuyv) {
  std::lock_guard lock(mutex_);
  frame_ = std::move(yuyv);
  frame_.resize(frame_bytes());
  return ++version_;
}

bool LoopbackCamera::wait_shown(std::uint64_t version, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard lock(mutex_);
      if (std::all_of(buffer_version_.begin(), buffer_version_.end(),
                      [&](std::uint64_t v) { return v != ~std::uint64_t{0} && v >= version; })) {
        return true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

BenchResult<void> LoopbackCamera::set_capture_control(const std::string& name, std::int32_t value) {
  return capture_.set_control(name, value);
}

std::string LoopbackCamera::thread_error() const {
  std::lock_guard lock(mutex_);
  return thread_error_;
}

void LoopbackCamera::run() {
  while (!stop_) {
    auto index = output_.next_free_output(100);
    if (!index) {
      continue;  // vivid returns output buffers at the frame rate; a slow machine may lag
    }
    if (error_requests_.exchange(0) > 0) {
      // Just after an output tick: the capture tick comes next (see request_capture_error).
      auto pressed = capture_.set_control("Inject V4L2_BUF_FLAG_ERROR", 1);
      if (!pressed) {
        std::lock_guard lock(mutex_);
        if (thread_error_.empty()) {
          thread_error_ = pressed.error();
        }
      }
    }
    std::uint32_t bytes = 0;
    std::uint64_t held = 0;
    {
      std::lock_guard lock(mutex_);
      auto dst = output_.buffer(*index);
      bytes = static_cast<std::uint32_t>(std::min(dst.size(), frame_.size()));
      held = buffer_version_[*index];
      if (held != version_) {
        std::memcpy(dst.data(), frame_.data(), bytes);
        held = version_;
      }
    }
    auto queued = output_.queue(*index, bytes);
    std::lock_guard lock(mutex_);
    if (!queued) {
      if (thread_error_.empty()) {
        thread_error_ = queued.error();
      }
      continue;
    }
    buffer_version_[*index] = held;
  }
}

std::vector<std::uint8_t> frame_from_grey(const std::uint8_t* grey, std::uint32_t grey_width,
                                          std::uint32_t grey_height, std::uint32_t scale,
                                          const FrameFormat& frame, std::uint32_t left,
                                          std::uint32_t top, std::uint8_t fill) {
  const bool yuyv = frame.fourcc == V4L2_PIX_FMT_YUYV;
  const std::uint32_t bpp = yuyv ? 2 : 1;
  std::vector<std::uint8_t> out(static_cast<std::size_t>(frame.bytes_per_line) * frame.height,
                                yuyv ? 128 : fill);
  for (std::uint32_t y = 0; y < frame.height; ++y) {
    std::uint8_t* row = out.data() + static_cast<std::size_t>(y) * frame.bytes_per_line;
    for (std::uint32_t x = 0; x < frame.width; ++x) {
      std::uint8_t luma = fill;
      if (x >= left && y >= top) {
        const std::uint32_t gx = (x - left) / scale;
        const std::uint32_t gy = (y - top) / scale;
        if (gx < grey_width && gy < grey_height) {
          luma = grey[static_cast<std::size_t>(gy) * grey_width + gx];
        }
      }
      row[bpp * x] = luma;
    }
  }
  return out;
}

BenchResult<LoopbackNodes> find_loopback_nodes(const std::string& selector) {
  auto wanted = drivers::v4l2::parse_selector(selector);
  if (!wanted) {
    return std::unexpected("camera selector '" + selector + "': " + wanted.error());
  }
  struct Node {
    std::string path, driver, card, bus_info;
    std::uint32_t caps = 0;
  };
  std::vector<Node> nodes;
  for (int i = 0; i < 64; ++i) {
    const std::string path = "/dev/video" + std::to_string(i);
    const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
      continue;
    }
    v4l2_capability cap{};
    if (::ioctl(fd, VIDIOC_QUERYCAP, &cap) == 0) {
      nodes.push_back(
          {path, reinterpret_cast<const char*>(cap.driver), reinterpret_cast<const char*>(cap.card),
           reinterpret_cast<const char*>(cap.bus_info),
           (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities});
    }
    ::close(fd);
  }
  for (const auto& n : nodes) {
    const bool is_capture = (n.caps & V4L2_CAP_VIDEO_CAPTURE) != 0;
    const bool chosen =
        wanted->by_path() ? n.path == wanted->path : wanted->matches(n.driver, n.card, n.bus_info);
    if (!is_capture || !chosen) {
      continue;
    }
    for (const auto& o : nodes) {
      if ((o.caps & V4L2_CAP_VIDEO_OUTPUT) != 0 && o.bus_info == n.bus_info) {
        return LoopbackNodes{n.path, o.path, n.bus_info};
      }
    }
    return std::unexpected("camera '" + selector + "' is " + n.path + " (" + n.bus_info +
                           "), which has no output node to loop back from");
  }
  return std::unexpected("no capture node matches camera '" + selector + "' among " +
                         std::to_string(nodes.size()) + " video nodes");
}

}  // namespace marvel::hil
