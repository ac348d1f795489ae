// Recorded stereo sequences in memory: a sequence directory's manifest (docs/sequence-format.md).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "marvel/core/rig.hpp"
#include "marvel/hal/odometry.hpp"

namespace marvel::sim {

/// The manifest format version this library reads and writes.
inline constexpr std::int64_t kSequenceFormatVersion = 1;
/// Name of the manifest inside a sequence directory. A directory without it is not a sequence
/// (the writer renames the manifest into place last, so a half-written sequence has none).
inline constexpr std::string_view kManifestFileName = "sequence.toml";
/// Most views one sequence may hold (18 views at 20 deg is the thesis' largest set).
inline constexpr int kMaxSequenceViews = 360;

/// How the views of a visit were taken (thesis 2.3.5).
enum class AcquisitionMode : std::uint8_t {
  /// "turntable": the cameras on a rotary stage; the reported angle is the stage's encoder or
  /// stepper count (better than 1-2 deg).
  turntable,
  /// "robot-turning": the robot turns in place; the reported angle is its odometry heading,
  /// which slips (the thesis measures the true rotation from image overlaps instead).
  robot_turning,
};

/// The manifest spelling, "turntable" or "robot-turning".
[[nodiscard]] std::string_view to_string(AcquisitionMode mode) noexcept;
/// The mode spelled `text` in a manifest; nullopt for any other text.
[[nodiscard]] std::optional<AcquisitionMode> parse_acquisition_mode(std::string_view text) noexcept;

/// The base's odometry as it was read when a view was taken (noisy reported values).
struct ViewOdometry {
  std::uint64_t timestamp_ns = 0;  ///< Recording clock time the estimate refers to.
  hal::Pose2 pose;                 ///< In the odometry frame (origin where it was last reset).
  hal::Pose2 increment;            ///< Motion since the previous view, in that view's frame.
};

/// Ground truth of one view, known only for simulated or surveyed recordings. Every member is
/// optional; a real recording usually has none.
struct ViewTruth {
  /// True pose of the rig frame (origin on the floor below the left focal point, thesis 2.3.1)
  /// in the room frame: position of that origin and the angle from the room's x axis to the
  /// rig frame's x axis, counter-clockwise.
  std::optional<hal::Pose2> rig_pose;
  /// True rotation of the rig at this view, degrees counter-clockwise from its home heading.
  std::optional<double> angle_deg;
  /// Left-image disparity (thesis delta of Eq. 2.1, pixels) as a PFM file name relative to the
  /// sequence directory; empty when absent. Pixels without a true match hold +infinity.
  std::string left_disparity_file;
  /// Left-image depth (the y distance d of Eq. 2.1, millimetres) as a PFM file name; empty when
  /// absent. Pixels without a true depth hold +infinity.
  std::string left_depth_file;

  [[nodiscard]] bool empty() const noexcept {
    return !rig_pose && !angle_deg && left_disparity_file.empty() && left_depth_file.empty();
  }
};

/// One recorded view: where the rig was told to go, what it reported, and the image pair.
struct SequenceView {
  int index = 0;                         ///< 0..view_count-1, unique; the order of acquisition.
  double commanded_angle_deg = 0.0;      ///< Angle commanded to the stage / robot, [0, 360).
  double reported_angle_deg = 0.0;       ///< Angle the stage or the odometry reported, |.| <= 3600.
  std::uint64_t left_timestamp_ns = 0;   ///< Recording clock; non-decreasing with the index.
  std::uint64_t right_timestamp_ns = 0;  ///< Recording clock.
  std::string left_image;   ///< PGM or PNG file name relative to the sequence directory.
  std::string right_image;  ///< PGM or PNG file name relative to the sequence directory.
  std::optional<ViewOdometry> odometry;  ///< Present in every view or in none.
  ViewTruth truth;
};

/// Optional ground truth of the whole visit.
struct VisitTruth {
  std::string room;                ///< Name of the true room; empty when not given.
  std::optional<hal::Pose2> pose;  ///< True room-frame pose of the rig frame at home (0 deg).
};

/// Everything of a manifest except the views.
struct SequenceHeader {
  std::string description;  ///< Free text (may be empty).
  std::string source;       ///< Who recorded it, e.g. "marvel-render 0.1" or "robot marvel-01".
  AcquisitionMode mode = AcquisitionMode::turntable;
  core::StereoRig rig;  ///< Geometry the images were taken with; images are rig.image in size.
  std::string calibration_reference;  ///< Which calibration the rig values came from (non-empty).
  std::optional<VisitTruth> visit_truth;
};

/// A loaded sequence: its directory, header and views. views[i].index == i.
struct Sequence {
  std::filesystem::path directory;  ///< As the caller named it; file names are relative to it.
  SequenceHeader header;
  std::vector<SequenceView> views;

  /// The path of a file named in the manifest.
  [[nodiscard]] std::filesystem::path file(std::string_view name) const {
    return directory / std::filesystem::path(name);
  }
};

}  // namespace marvel::sim
