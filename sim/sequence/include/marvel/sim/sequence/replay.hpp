// The replay HAL: a recorded sequence played back as hal::StereoCamera, Turntable and Odometry.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "marvel/core/image.hpp"
#include "marvel/hal/clock.hpp"
#include "marvel/hal/odometry.hpp"
#include "marvel/hal/stereo_camera.hpp"
#include "marvel/hal/turntable.hpp"
#include "marvel/imageio/read.hpp"
#include "marvel/sim/sequence/sequence.hpp"
#include "marvel/sim/sequence/sequence_error.hpp"

namespace marvel::sim {

/// Which view a ReplayStereoCamera delivers.
enum class ReplayCaptureMode : std::uint8_t {
  /// The view the rig stands at: the one the turntable (or turning robot) last arrived at.
  follow_turntable,
  /// The next view in index order on every capture, wrapping after the last (a video-like
  /// playback for tools that run without a turntable).
  sequential,
};

/// Fixed settings of a replay. Ranges are checked by ReplaySession::open (invalid_argument).
struct ReplayConfig {
  /// Rotation rate of the simulated stage / robot, (0, 3600] deg/s.
  double speed_deg_per_s = 45.0;
  /// A move_to() target selects the view whose commanded angle is nearest to it (modulo 360) if
  /// it lies within this many degrees, [0, 180); otherwise move_to() fails with not_found.
  double view_tolerance_deg = 2.0;
  /// A home() that has not finished after this long faults with timeout, > 0.
  std::uint64_t home_timeout_ns = 30'000'000'000;
  /// Where the unhomed stage stands when the session opens, degrees, finite.
  double start_position_deg = 0.0;
  /// The camera's frame period; capture() waits for the next frame on the clock, > 0.
  std::uint64_t frame_period_ns = 33'333'333;
  ReplayCaptureMode capture_mode = ReplayCaptureMode::follow_turntable;
};

class ReplayStereoCamera;
class ReplayTurntable;
class ReplayOdometry;

/// The shared state of one replay: the loaded sequence, the session's clock, which view the rig
/// stands at, and the fault-injection switches. The devices hold it by shared_ptr; the clock
/// must outlive the session. One thread uses a session and its devices.
class ReplaySession {
 public:
  /// Opens a replay of `sequence` on `clock`. The rig starts at the view nearest to
  /// config.start_position_deg (none if no view is within the tolerance; odometry then reads
  /// view 0). Errors: invalid_argument (config out of range, no views).
  [[nodiscard]] static SequenceResult<std::shared_ptr<ReplaySession>> open(
      Sequence sequence, hal::Clock& clock, ReplayConfig config = {});

  [[nodiscard]] const Sequence& sequence() const noexcept { return sequence_; }
  [[nodiscard]] const ReplayConfig& config() const noexcept { return config_; }
  [[nodiscard]] hal::Clock& clock() const noexcept { return clock_; }

  /// The view whose commanded angle is nearest to `angle_deg` (modulo 360, ties to the lower
  /// index) if within config().view_tolerance_deg; nullopt otherwise or for non-finite angles.
  [[nodiscard]] std::optional<int> view_near(double angle_deg) const noexcept;
  /// The view the rig stands at; nullopt while it moves or after it stopped between views.
  [[nodiscard]] std::optional<int> current_view() const noexcept { return current_view_; }
  /// The last view the rig stood at (the odometry's source) and the clock time it got there.
  [[nodiscard]] int last_view() const noexcept { return last_view_; }
  [[nodiscard]] std::uint64_t last_arrival_ns() const noexcept { return last_arrival_ns_; }

  // Fault injection (tests). One-shot switches are consumed by the call they affect.
  /// The next `count` frames are lost: the next delivered pair reports them in dropped_before
  /// (and in sequential mode `count` views are skipped).
  void drop_next_frames(std::uint32_t count = 1) noexcept { faults_.drop_frames += count; }
  /// The next capture() waits its full timeout on the clock and returns timeout.
  void time_out_next_capture() noexcept { faults_.time_out_capture = true; }
  /// While set, home() never finds home: after config().home_timeout_ns it faults (timeout).
  void fail_homing(bool fail = true) noexcept { faults_.fail_homing = fail; }
  /// The next capture() finds its image file missing (not_found), as if it had been deleted.
  void lose_next_image() noexcept { faults_.lose_image = true; }
  /// The next capture() finds its image file corrupt (corrupt_data), as if it were damaged.
  void corrupt_next_image() noexcept { faults_.corrupt_image = true; }

 private:
  friend class ReplayStereoCamera;
  friend class ReplayTurntable;
  friend class ReplayOdometry;

  struct Faults {
    std::uint32_t drop_frames = 0;
    bool time_out_capture = false;
    bool fail_homing = false;
    bool lose_image = false;
    bool corrupt_image = false;
  };

  ReplaySession(Sequence sequence, hal::Clock& clock, ReplayConfig config);

  void arrive_at(int view, std::uint64_t now_ns) noexcept;
  void leave_view() noexcept { current_view_.reset(); }

  Sequence sequence_;
  hal::Clock& clock_;
  ReplayConfig config_;
  std::optional<int> current_view_;
  int last_view_ = 0;
  std::uint64_t last_arrival_ns_ = 0;
  Faults faults_;
};

/// hal::StereoCamera over a session: capture() reads the current view's image files from disk
/// into the caller's buffers.
///
/// Timing: frames come every frame_period_ns on the session clock from start(); capture() sleeps
/// on the clock until the next frame (at most timeout_ns) and stamps it with that clock time;
/// the right timestamp keeps the recorded right-minus-left offset. Errors beyond the interface's:
/// not_found when no recorded view is at the rig's position (moving, stopped between views;
/// returned at once, no frame consumed) or when the view's image file is missing; corrupt_data
/// when an image file cannot be decoded or is not the rig's size; io_error for other read
/// failures. A failed frame counts as dropped (and corrupt ones as error frames); the next
/// delivered pair reports it in dropped_before. State machine: stopped -> streaming (start) ->
/// stopped (stop).
class ReplayStereoCamera final : public hal::StereoCamera {
 public:
  /// Reserves the read buffer for the largest image file of the sequence and the decoder's row
  /// pointers for the rig's height (no per-frame growth; images decode straight into the
  /// caller's buffers, see imageio::decode_image_u8_into).
  explicit ReplayStereoCamera(std::shared_ptr<ReplaySession> session);

  hal::Result<void> start() override;
  hal::Result<void> stop() override;
  [[nodiscard]] core::ImageSize image_size() const noexcept override;
  hal::Result<hal::StereoFrameInfo> capture(core::ImageU8 left, core::ImageU8 right,
                                            std::uint64_t timeout_ns) override;
  [[nodiscard]] hal::StereoCameraCounters counters() const noexcept override { return counters_; }

  /// The view index of the last delivered pair; nullopt before the first.
  [[nodiscard]] std::optional<int> last_delivered_view() const noexcept { return last_view_; }

 private:
  enum class State : std::uint8_t { stopped, streaming };

  /// Reads `name` of the sequence into `out` (rig size). not_found, corrupt_data, io_error.
  hal::Result<void> load(const std::string& name, core::ImageU8 out);

  std::shared_ptr<ReplaySession> session_;
  State state_ = State::stopped;
  std::vector<std::uint8_t> file_bytes_;
  imageio::DecodeScratch decode_scratch_;
  std::uint64_t next_frame_ns_ = 0;
  std::uint32_t sequence_ = 0;
  std::uint32_t pending_dropped_ = 0;
  int next_sequential_view_ = 0;
  std::optional<int> last_view_;
  hal::StereoCameraCounters counters_{};
};

/// Counters of a replay turntable since construction.
struct ReplayTurntableCounters {
  std::uint64_t homes = 0;               ///< home() commands accepted.
  std::uint64_t moves = 0;               ///< move_to() commands accepted.
  std::uint64_t unrecorded_targets = 0;  ///< move_to() refused with not_found.
  std::uint64_t faults = 0;              ///< Operations that ended in the fault state.
};

/// hal::Turntable over a session: the recorded stage, or the robot turning in place (same
/// interface). It turns the short way at config().speed_deg_per_s on the times given to
/// service(). move_to() selects the recorded view nearest the target (ReplaySession::view_near);
/// not_found if none is within the tolerance (the stage then does not move). On arrival the
/// position reads that view's recorded reported angle (modulo 360), i.e. the encoder's or the
/// odometry's error is replayed. home() turns to 0 the same way; with fail_homing() set it turns
/// on and faults with timeout after home_timeout_ns. States: hal::TurntableState.
class ReplayTurntable final : public hal::Turntable {
 public:
  explicit ReplayTurntable(std::shared_ptr<ReplaySession> session);

  hal::Result<void> home() override;
  hal::Result<void> move_to(double angle_deg) override;
  hal::Result<void> stop() override;
  hal::Result<void> service(std::uint64_t now_ns) override;
  [[nodiscard]] hal::TurntableStatus status() const noexcept override;

  [[nodiscard]] ReplayTurntableCounters counters() const noexcept { return counters_; }

 private:
  void start_operation(hal::TurntableState state, double target_deg, std::optional<int> view);

  std::shared_ptr<ReplaySession> session_;
  hal::TurntableState state_ = hal::TurntableState::unhomed;
  double position_deg_ = 0.0;
  double target_deg_ = 0.0;
  std::optional<int> target_view_;
  hal::Error fault_ = hal::Error::fault;
  std::uint64_t op_start_ns_ = 0;
  std::uint64_t last_ns_ = 0;
  ReplayTurntableCounters counters_{};
};

/// hal::Odometry over a session: read() returns the recorded (noisy) odometry pose of the last
/// view the rig arrived at, relative to the pose at the last reset(), stamped with the clock time
/// of that arrival. The increment is the motion since the previous read(), so increments compose
/// to the pose. Sequences recorded without odometry give not_supported for read() and reset().
class ReplayOdometry final : public hal::Odometry {
 public:
  explicit ReplayOdometry(std::shared_ptr<ReplaySession> session);

  hal::Result<hal::OdometrySample> read() override;
  hal::Result<void> reset() override;

 private:
  std::shared_ptr<ReplaySession> session_;
  hal::Pose2 origin_{};     ///< Recorded pose that reads as the origin.
  hal::Pose2 last_read_{};  ///< Pose returned by the previous read().
  std::uint64_t last_timestamp_ns_ = 0;
};

}  // namespace marvel::sim
