// Test helper: a small synthetic recorded sequence (distinct patterns per view) in a temp dir.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "marvel/imageio/image.hpp"
#include "marvel/sim/sequence/pfm.hpp"
#include "marvel/sim/sequence/sequence.hpp"
#include "marvel/sim/sequence/sequence_writer.hpp"

namespace marvel::test {

/// A fresh directory under the system temp directory, removed with its contents on destruction.
class TempDir {
 public:
  explicit TempDir(std::string_view tag);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
};

/// What the synthetic sequence holds, generated (not read back), for comparisons.
struct SyntheticSequence {
  sim::SequenceHeader header;
  std::vector<sim::SequenceView> views;  ///< As given to the writer (file names left empty).
  std::vector<imageio::Image8> left, right;
  std::vector<sim::FloatImage> disparity, depth_mm;
};

struct SyntheticOptions {
  int views = 8;
  double step_deg = 45.0;
  int width = 64;
  int height = 48;
  sim::AcquisitionMode mode = sim::AcquisitionMode::turntable;
  bool odometry = true;
  bool ground_truth = true;
};

/// Generates the sequence: view k's pixels depend on k (no two views alike), reported angles
/// carry up to +-0.2 deg of deterministic "encoder" noise, odometry drifts slowly.
[[nodiscard]] SyntheticSequence make_synthetic(const SyntheticOptions& options = {});

/// Largest |reported - commanded| of the synthetic views, degrees.
[[nodiscard]] double max_reported_error_deg(const SyntheticSequence& s);

/// Writes `s` with the SequenceWriter into `directory`; REQUIREs success; returns the read-back.
/// `durable` = false skips the fsyncs (keeps the tests fast on slow disks).
sim::Sequence write_synthetic(const SyntheticSequence& s, const std::filesystem::path& directory,
                              sim::SequenceImageFormat format = sim::SequenceImageFormat::png,
                              bool durable = false);

}  // namespace marvel::test
