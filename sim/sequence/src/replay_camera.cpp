// The replay stereo camera: a view's recorded image files read from disk into caller buffers.
#include "marvel/sim/sequence/replay.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <span>
#include <system_error>
#include <utility>

#include "marvel/imageio/read.hpp"

namespace marvel::sim {

ReplayStereoCamera::ReplayStereoCamera(std::shared_ptr<ReplaySession> session)
    : session_(std::move(session)) {
  std::uintmax_t largest = 0;
  for (const SequenceView& view : session_->sequence().views) {
    for (const std::string* name : {&view.left_image, &view.right_image}) {
      std::error_code ec;
      const std::uintmax_t size = std::filesystem::file_size(session_->sequence().file(*name), ec);
      if (!ec) largest = std::max(largest, size);
    }
  }
  file_bytes_.reserve(static_cast<std::size_t>(largest));
  decode_scratch_.reserve(0, session_->sequence().header.rig.image.height);
}

core::ImageSize ReplayStereoCamera::image_size() const noexcept {
  return session_->sequence().header.rig.image;
}

hal::Result<void> ReplayStereoCamera::start() {
  state_ = State::streaming;
  sequence_ = 0;
  pending_dropped_ = 0;
  counters_ = {};
  next_frame_ns_ = session_->clock().now_ns() + session_->config().frame_period_ns;
  return {};
}

hal::Result<void> ReplayStereoCamera::stop() {
  state_ = State::stopped;
  return {};
}

hal::Result<void> ReplayStereoCamera::load(const std::string& name, core::ImageU8 out) {
  ReplaySession::Faults& faults = session_->faults_;
  if (faults.lose_image) {
    faults.lose_image = false;
    return std::unexpected(hal::Error::not_found);
  }
  const std::filesystem::path path = session_->sequence().file(name);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    return std::unexpected(errno == ENOENT ? hal::Error::not_found : hal::Error::io_error);
  }
  struct stat st {};
  bool ok = ::fstat(fd, &st) == 0 && st.st_size >= 0;
  if (ok) {
    // Within the capacity reserved at construction this does not allocate.
    file_bytes_.resize(static_cast<std::size_t>(st.st_size));
    std::size_t done = 0;
    while (ok && done < file_bytes_.size()) {
      const ssize_t n = ::read(fd, file_bytes_.data() + done, file_bytes_.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        ok = n == 0 ? (file_bytes_.resize(done), true) : false;
        break;
      }
      done += static_cast<std::size_t>(n);
    }
  }
  ::close(fd);
  if (!ok) return std::unexpected(hal::Error::io_error);
  if (faults.corrupt_image) {
    faults.corrupt_image = false;
    return std::unexpected(hal::Error::corrupt_data);
  }
  // Straight into the caller's buffer; a file of another size than the rig's is size_mismatch.
  if (!imageio::decode_image_u8_into(file_bytes_, name, out, {}, decode_scratch_)) {
    return std::unexpected(hal::Error::corrupt_data);
  }
  return {};
}

hal::Result<hal::StereoFrameInfo> ReplayStereoCamera::capture(core::ImageU8 left,
                                                              core::ImageU8 right,
                                                              std::uint64_t timeout_ns) {
  if (state_ != State::streaming) return std::unexpected(hal::Error::not_ready);
  const core::ImageSize size = image_size();
  if (left.size() != size || right.size() != size || left.data() == nullptr ||
      right.data() == nullptr) {
    return std::unexpected(hal::Error::invalid_argument);
  }
  hal::Clock& clock = session_->clock();
  ReplaySession::Faults& faults = session_->faults_;
  const ReplayConfig& config = session_->config();
  const std::uint64_t now = clock.now_ns();
  const std::uint64_t deadline = timeout_ns > UINT64_MAX - now ? UINT64_MAX : now + timeout_ns;
  if (faults.time_out_capture) {
    faults.time_out_capture = false;
    clock.sleep_until_ns(deadline);
    ++counters_.timeouts;
    return std::unexpected(hal::Error::timeout);
  }

  const auto view_count = static_cast<int>(session_->sequence().views.size());
  const bool sequential = config.capture_mode == ReplayCaptureMode::sequential;
  int view = 0;
  if (sequential) {
    view = next_sequential_view_;
  } else if (const auto current = session_->current_view()) {
    view = *current;
  } else {
    return std::unexpected(hal::Error::not_found);  // no recorded view at this position
  }

  // Frames lost by fault injection are never delivered; the next one is.
  const std::uint32_t lost = faults.drop_frames;
  faults.drop_frames = 0;
  counters_.dropped_frames += lost;
  pending_dropped_ += lost;
  if (sequential) view = static_cast<int>((view + static_cast<std::int64_t>(lost)) % view_count);
  const std::uint64_t frame_ns =
      std::max(next_frame_ns_, now) + static_cast<std::uint64_t>(lost) * config.frame_period_ns;
  if (frame_ns > deadline) {
    // The frame comes later than the caller waits: it stays due for the next capture().
    next_frame_ns_ = frame_ns;
    if (sequential) next_sequential_view_ = view;
    clock.sleep_until_ns(deadline);
    ++counters_.timeouts;
    return std::unexpected(hal::Error::timeout);
  }
  next_frame_ns_ = frame_ns + config.frame_period_ns;
  if (sequential) next_sequential_view_ = (view + 1) % view_count;
  clock.sleep_until_ns(frame_ns);

  const SequenceView& record = session_->sequence().views[static_cast<std::size_t>(view)];
  hal::Result<void> loaded = load(record.left_image, left);
  if (loaded) loaded = load(record.right_image, right);
  if (!loaded) {
    ++counters_.dropped_frames;
    ++pending_dropped_;
    if (loaded.error() == hal::Error::corrupt_data) ++counters_.error_frames;
    return std::unexpected(loaded.error());
  }

  const auto skew_ns = static_cast<std::int64_t>(record.right_timestamp_ns) -
                       static_cast<std::int64_t>(record.left_timestamp_ns);
  const std::uint64_t right_ns = skew_ns >= 0
                                     ? frame_ns + static_cast<std::uint64_t>(skew_ns)
                                     : (static_cast<std::uint64_t>(-skew_ns) > frame_ns
                                            ? 0
                                            : frame_ns - static_cast<std::uint64_t>(-skew_ns));
  const hal::StereoFrameInfo info{.left_timestamp_ns = frame_ns,
                                  .right_timestamp_ns = right_ns,
                                  .sequence = sequence_++,
                                  .dropped_before = pending_dropped_};
  pending_dropped_ = 0;
  ++counters_.pairs;
  last_view_ = view;
  if (sequential) session_->arrive_at(view, frame_ns);
  return info;
}

}  // namespace marvel::sim
