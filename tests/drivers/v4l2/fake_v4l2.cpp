// FakeV4l2System: the VIDIOC_* requests the V4L2 camera uses, served from memory.
#include "fake_v4l2.hpp"

#include <linux/videodev2.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace marvel::test {
namespace {

constexpr std::int64_t kOffsetStep = 0x100000;  ///< mmap offset of buffer i is i * this.

void copy_text(__u8* dst, std::size_t size, const std::string& text) {
  std::memset(dst, 0, size);
  std::memcpy(dst, text.data(), std::min(size - 1, text.size()));
}

class FakeNode final : public drivers::v4l2::V4l2Node {
 public:
  FakeNode(FakeV4l2System& system, FakeNodeState& state) : system_(system), state_(state) {}

  [[nodiscard]] FakeNodeState& state() const noexcept { return state_; }

  int ioctl(unsigned long request, void* arg) noexcept override {
    FakeNodeState& s = state_;
    const FakeNodeSpec& spec = s.spec;
    const std::uint32_t caps =
        spec.device_caps != 0 ? spec.device_caps : V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
    switch (request) {
      case VIDIOC_QUERYCAP: {
        if (s.fail_querycap != 0) return s.fail_querycap;
        auto* cap = static_cast<v4l2_capability*>(arg);
        *cap = {};
        copy_text(cap->driver, sizeof cap->driver, spec.driver);
        copy_text(cap->card, sizeof cap->card, spec.card);
        copy_text(cap->bus_info, sizeof cap->bus_info, spec.bus_info);
        cap->device_caps = caps;
        cap->capabilities = caps | V4L2_CAP_DEVICE_CAPS;
        return 0;
      }
      case VIDIOC_G_INPUT: *static_cast<int*>(arg) = 0; return 0;
      case VIDIOC_S_INPUT: return *static_cast<int*>(arg) == 0 ? 0 : -EINVAL;
      case VIDIOC_ENUMINPUT: {
        auto* input = static_cast<v4l2_input*>(arg);
        if (input->index != 0) return -EINVAL;
        copy_text(input->name, sizeof input->name, spec.dv_timings ? "HDMI 0" : "Camera 0");
        input->type = V4L2_INPUT_TYPE_CAMERA;
        input->capabilities = spec.dv_timings ? V4L2_IN_CAP_DV_TIMINGS : 0;
        return 0;
      }
      case VIDIOC_QUERY_DV_TIMINGS:
      case VIDIOC_G_DV_TIMINGS: {
        if (!spec.dv_timings) return -ENOTTY;
        if (request == VIDIOC_QUERY_DV_TIMINGS && !spec.dv_locked) return -ENOLINK;
        auto* t = static_cast<v4l2_dv_timings*>(arg);
        *t = {};
        t->type = V4L2_DV_BT_656_1120;
        t->bt.width = static_cast<__u32>(spec.dv_size.width);
        t->bt.height = static_cast<__u32>(spec.dv_size.height);
        return 0;
      }
      case VIDIOC_S_DV_TIMINGS: {
        if (!spec.dv_timings) return -ENOTTY;
        s.dv_set = true;
        return 0;
      }
      case VIDIOC_ENUM_FMT: {
        auto* desc = static_cast<v4l2_fmtdesc*>(arg);
        const std::vector<std::uint32_t> yuyv{V4L2_PIX_FMT_YUYV};
        const auto& formats = spec.formats.empty() ? yuyv : spec.formats;
        if (desc->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || desc->index >= formats.size()) {
          return -EINVAL;
        }
        desc->pixelformat = formats[desc->index];
        return 0;
      }
      case VIDIOC_S_FMT: {
        if (!s.buffers.empty()) return -EBUSY;
        auto* f = static_cast<v4l2_format*>(arg);
        const std::vector<std::uint32_t> yuyv{V4L2_PIX_FMT_YUYV};
        const auto& formats = spec.formats.empty() ? yuyv : spec.formats;
        if (std::find(formats.begin(), formats.end(), f->fmt.pix.pixelformat) == formats.end()) {
          f->fmt.pix.pixelformat = formats.front();
        }
        core::ImageSize size = spec.max_size;
        if (spec.dv_timings) {
          size = spec.dv_size;
        } else {
          size.width = std::min(size.width, static_cast<int>(f->fmt.pix.width));
          size.height = std::min(size.height, static_cast<int>(f->fmt.pix.height));
        }
        const std::uint32_t bpp = f->fmt.pix.pixelformat == V4L2_PIX_FMT_YUYV ? 2 : 1;
        f->fmt.pix.width = static_cast<__u32>(size.width);
        f->fmt.pix.height = static_cast<__u32>(size.height);
        f->fmt.pix.bytesperline = static_cast<__u32>(size.width) * bpp + spec.row_padding;
        f->fmt.pix.sizeimage = f->fmt.pix.bytesperline * f->fmt.pix.height;
        s.set_width = f->fmt.pix.width;
        s.set_height = f->fmt.pix.height;
        s.set_format = f->fmt.pix.pixelformat;
        s.bytes_per_line = f->fmt.pix.bytesperline;
        return 0;
      }
      case VIDIOC_REQBUFS: {
        auto* req = static_cast<v4l2_requestbuffers*>(arg);
        if (req->memory != V4L2_MEMORY_MMAP) return -EINVAL;
        if (s.streaming) return -EBUSY;
        s.queued.clear();
        s.done.clear();
        if (req->count == 0) {
          ++s.reqbufs_zero;
          s.buffers.clear();
          return 0;
        }
        req->count = std::min(req->count, spec.max_buffers);
        s.buffers.assign(req->count, std::vector<std::uint8_t>(s.bytes_per_line * s.set_height, 0));
        s.queued.reserve(req->count);
        s.done.reserve(req->count);
        return 0;
      }
      case VIDIOC_QUERYBUF: {
        auto* buf = static_cast<v4l2_buffer*>(arg);
        if (buf->index >= s.buffers.size()) return -EINVAL;
        buf->m.offset = static_cast<__u32>(buf->index * kOffsetStep);
        buf->length = static_cast<__u32>(s.buffers[buf->index].size());
        return 0;
      }
      case VIDIOC_QBUF: {
        auto* buf = static_cast<v4l2_buffer*>(arg);
        if (buf->index >= s.buffers.size()) return -EINVAL;
        if (std::find(s.queued.begin(), s.queued.end(), buf->index) != s.queued.end()) {
          return -EINVAL;
        }
        s.queued.push_back(buf->index);
        return 0;
      }
      case VIDIOC_DQBUF: {
        if (s.eintr_dqbuf > 0) {
          --s.eintr_dqbuf;
          return -EINTR;
        }
        system_.advance(s);
        if (s.done.empty()) return -EAGAIN;
        const FakeNodeState::Done d = s.done.front();
        s.done.erase(s.done.begin());
        auto* buf = static_cast<v4l2_buffer*>(arg);
        buf->index = d.index;
        buf->sequence = d.sequence;
        buf->bytesused = static_cast<__u32>(s.buffers[d.index].size());
        buf->timestamp.tv_sec = static_cast<time_t>(d.timestamp_ns / 1'000'000'000u);
        buf->timestamp.tv_usec = static_cast<suseconds_t>((d.timestamp_ns % 1'000'000'000u) / 1000);
        buf->flags = (spec.monotonic ? V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC : 0) |
                     (d.error ? V4L2_BUF_FLAG_ERROR : 0);
        return 0;
      }
      case VIDIOC_STREAMON:
        if (s.buffers.empty()) return -EINVAL;
        s.streaming = true;
        ++s.streamons;
        s.stream_start_ns = system_.clock().now_ns();
        s.next_frame = 0;
        return 0;
      case VIDIOC_STREAMOFF:
        s.streaming = false;
        ++s.streamoffs;
        s.queued.clear();
        s.done.clear();
        return 0;
      default: return -ENOTTY;
    }
  }

  void* map(std::size_t length, std::int64_t offset) noexcept override {
    const auto index = static_cast<std::size_t>(offset / kOffsetStep);
    if (index >= state_.buffers.size() || length != state_.buffers[index].size()) return nullptr;
    ++state_.maps;
    return state_.buffers[index].data();
  }
  void unmap(void*, std::size_t) noexcept override { ++state_.unmaps; }

 private:
  FakeV4l2System& system_;
  FakeNodeState& state_;
};

}  // namespace

FakeNodeState& FakeV4l2System::add(FakeNodeSpec spec) {
  nodes_.push_back(std::make_unique<FakeNodeState>());
  nodes_.back()->spec = std::move(spec);
  return *nodes_.back();
}

std::expected<std::unique_ptr<drivers::v4l2::V4l2Node>, int> FakeV4l2System::open(
    const std::string& path) {
  for (auto& node : nodes_) {
    if (node->spec.path != path) continue;
    ++node->opens;
    return std::make_unique<FakeNode>(*this, *node);
  }
  return std::unexpected(ENOENT);
}

std::vector<std::string> FakeV4l2System::video_nodes() {
  std::vector<std::string> out;
  for (const auto& node : nodes_) out.push_back(node->spec.path);
  return out;
}

void FakeV4l2System::advance(FakeNodeState& s) noexcept {
  if (!s.streaming) return;
  const std::uint64_t now = clock_.now_ns();
  while (true) {
    const std::uint64_t t =
        s.stream_start_ns + s.spec.offset_ns + std::uint64_t{s.next_frame} * s.spec.period_ns;
    if (t > now || t >= s.stall_at_ns) return;
    const std::uint32_t k = s.next_frame++;
    if (s.lost_frames.contains(k) || s.queued.empty()) continue;
    const std::uint32_t index = s.queued.front();
    s.queued.erase(s.queued.begin());
    std::vector<std::uint8_t>& pixels = s.buffers[index];
    const bool yuyv = s.set_format == V4L2_PIX_FMT_YUYV;
    for (std::uint32_t y = 0; y < s.set_height; ++y) {
      std::uint8_t* row = pixels.data() + y * s.bytes_per_line;
      for (std::uint32_t x = 0; x < s.set_width; ++x) {
        const std::uint8_t luma = pattern(static_cast<int>(x), static_cast<int>(y), k, s.spec.salt);
        if (yuyv) {
          row[2 * x] = luma;
          row[2 * x + 1] = 128;  // U or V
        } else {
          row[x] = luma;
        }
      }
    }
    s.done.push_back({index, k, t, s.error_frames.contains(k)});
  }
}

int FakeV4l2System::poll(std::span<drivers::v4l2::V4l2Node* const> nodes, std::span<bool> ready,
                         std::uint64_t timeout_ns) noexcept {
  if (eintr_poll > 0) {
    --eintr_poll;
    return -EINTR;
  }
  const auto check = [&] {
    int count = 0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      FakeNodeState& s = static_cast<FakeNode*>(nodes[i])->state();
      advance(s);
      ready[i] = !s.done.empty();
      if (ready[i]) ++count;
    }
    return count;
  };
  if (const int count = check(); count > 0) return count;
  // Sleep on the simulated clock until the next frame of any node, or the timeout.
  const std::uint64_t now = clock_.now_ns();
  std::uint64_t wake = now + timeout_ns;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const FakeNodeState& s = static_cast<FakeNode*>(nodes[i])->state();
    if (!s.streaming || s.queued.empty()) continue;
    const std::uint64_t t =
        s.stream_start_ns + s.spec.offset_ns + std::uint64_t{s.next_frame} * s.spec.period_ns;
    if (t < s.stall_at_ns && t < wake) wake = t;
  }
  if (wake > now) clock_.sleep_until_ns(wake);
  return check();
}

}  // namespace marvel::test
