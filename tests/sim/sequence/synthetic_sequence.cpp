// Test helper: a small synthetic recorded sequence (distinct patterns per view) in a temp dir.
#include "synthetic_sequence.hpp"

#include <unistd.h>
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <limits>

namespace marvel::test {

TempDir::TempDir(std::string_view tag) {
  static std::atomic<int> counter{0};
  path_ = std::filesystem::temp_directory_path() /
          ("marvel-seq-" + std::string(tag) + "-" + std::to_string(::getpid()) + "-" +
           std::to_string(counter++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

namespace {
hal::Pose2 relative(const hal::Pose2& frame, const hal::Pose2& pose) {
  const double dx = pose.x_m - frame.x_m, dy = pose.y_m - frame.y_m;
  const double c = std::cos(frame.theta_rad), s = std::sin(frame.theta_rad);
  return {c * dx + s * dy, -s * dx + c * dy, pose.theta_rad - frame.theta_rad};
}
}  // namespace

SyntheticSequence make_synthetic(const SyntheticOptions& o) {
  SyntheticSequence s;
  s.header.description = "synthetic test sequence: \"quoted\" text, tab\tand unicode \u00e9";
  s.header.source = "tests/sim/sequence synthetic generator";
  s.header.mode = o.mode;
  s.header.rig = core::StereoRig{.image = {o.width, o.height},
                                 .pixel_width_mm = 0.0276,
                                 .pixel_height_mm = 0.0268,
                                 .focal_length_mm = 8.5,
                                 .baseline_mm = 101.6,
                                 .camera_height_mm = 1133.475,
                                 .left_centre = {o.width / 2.0 + 0.25, o.height / 2.0 - 0.5},
                                 .right_centre = {o.width / 2.0 - 0.75, o.height / 2.0 + 0.125}};
  s.header.calibration_reference = "synthetic ideal rig (no calibration)";
  if (o.ground_truth) {
    s.header.visit_truth =
        sim::VisitTruth{.room = "synthetic-room", .pose = hal::Pose2{1.5, 2.0, 0.3}};
  }
  hal::Pose2 previous{};
  for (int k = 0; k < o.views; ++k) {
    sim::SequenceView v;
    v.index = k;
    v.commanded_angle_deg = o.step_deg * k;
    v.reported_angle_deg = v.commanded_angle_deg + ((k * 37) % 11 - 5) * 0.04;
    v.left_timestamp_ns = 1'000'000'000ULL + static_cast<std::uint64_t>(k) * 2'500'000'000ULL;
    v.right_timestamp_ns =
        k % 2 == 0 ? v.left_timestamp_ns + 150'000 : v.left_timestamp_ns - 120'000;
    if (o.odometry) {
      const hal::Pose2 pose{0.002 * k, -0.001 * k, v.reported_angle_deg * M_PI / 180.0 + 0.001 * k};
      v.odometry = sim::ViewOdometry{.timestamp_ns = v.left_timestamp_ns + 5'000,
                                     .pose = pose,
                                     .increment = k == 0 ? hal::Pose2{} : relative(previous, pose)};
      previous = pose;
    }
    imageio::Image8 left(o.width, o.height), right(o.width, o.height);
    for (int y = 0; y < o.height; ++y) {
      for (int x = 0; x < o.width; ++x) {
        left(x, y) = static_cast<std::uint8_t>((x * 5 + y * 3 + k * 29 + (x * y) % 7) & 0xFF);
        right(x, y) = static_cast<std::uint8_t>(((x + 3) * 5 + y * 3 + k * 29 + k) & 0xFF);
      }
    }
    s.left.push_back(std::move(left));
    s.right.push_back(std::move(right));
    if (o.ground_truth) {
      const double true_angle = v.commanded_angle_deg + 0.01 * k;
      const double a = 0.3 + true_angle * M_PI / 180.0;
      v.truth.rig_pose = hal::Pose2{1.5, 2.0, a};
      v.truth.angle_deg = true_angle;
      sim::FloatImage disparity(o.width, o.height), depth(o.width, o.height);
      for (int y = 0; y < o.height; ++y) {
        for (int x = 0; x < o.width; ++x) {
          const bool known = (x + y + k) % 9 != 0;
          const float d = 2.0f + 0.37f * static_cast<float>(x) + 0.011f * static_cast<float>(k * y);
          disparity(x, y) = known ? d : std::numeric_limits<float>::infinity();
          depth(x, y) = known ? static_cast<float>(8.5 * 101.6 / (0.0276 * d))
                              : std::numeric_limits<float>::infinity();
        }
      }
      s.disparity.push_back(std::move(disparity));
      s.depth_mm.push_back(std::move(depth));
    }
    s.views.push_back(std::move(v));
  }
  return s;
}

double max_reported_error_deg(const SyntheticSequence& s) {
  double worst = 0.0;
  for (const auto& v : s.views) {
    worst = std::max(worst, std::fabs(v.reported_angle_deg - v.commanded_angle_deg));
  }
  return worst;
}

sim::Sequence write_synthetic(const SyntheticSequence& s, const std::filesystem::path& directory,
                              sim::SequenceImageFormat format, bool durable) {
  auto writer = sim::SequenceWriter::create(directory, s.header,
                                            {.image_format = format, .durable = durable});
  REQUIRE(writer.has_value());
  for (std::size_t k = 0; k < s.views.size(); ++k) {
    sim::SequenceViewImages images{.left = s.left[k].view(), .right = s.right[k].view()};
    if (!s.disparity.empty()) {
      images.left_disparity = s.disparity[k].view();
      images.left_depth_mm = s.depth_mm[k].view();
    }
    const auto added = writer->add_view(s.views[k], images);
    INFO((added ? std::string() : added.error().describe()));
    REQUIRE(added.has_value());
  }
  auto done = writer->finish();
  INFO((done ? std::string() : done.error().describe()));
  REQUIRE(done.has_value());
  return std::move(*done);
}

}  // namespace marvel::test
