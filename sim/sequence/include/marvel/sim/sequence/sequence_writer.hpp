// Writing a recorded sequence directory: images first, the manifest atomically last.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "marvel/core/image.hpp"
#include "marvel/sim/sequence/sequence.hpp"
#include "marvel/sim/sequence/sequence_error.hpp"

namespace marvel::sim {

/// File format of the grey images the writer produces (the reader accepts both).
enum class SequenceImageFormat : std::uint8_t {
  png,  ///< 8-bit grey PNG, "view-007-left.png".
  pgm,  ///< Binary 8-bit PGM (P5), "view-007-left.pgm".
};

struct SequenceWriterOptions {
  SequenceImageFormat image_format = SequenceImageFormat::png;
  /// fsync every file and the directory (the recorder's setting). Off, the manifest is still
  /// renamed into place last, but a power loss may lose recently written files; for bulk
  /// simulated output and tests.
  bool durable = true;
};

/// The pixels of one view. left/right must have the rig's image size. The ground-truth images
/// are optional (empty view = absent); when given they must have the rig's image size too and
/// are stored losslessly as PFM (float32, +infinity = no value).
struct SequenceViewImages {
  core::ConstImageU8 left{};
  core::ConstImageU8 right{};
  core::ConstImageF32 left_disparity{};  ///< Pixels (thesis delta), +inf where unknown.
  core::ConstImageF32 left_depth_mm{};   ///< Millimetres (thesis d), +inf where unknown.
};

/// Writes one sequence: create(), add_view() for views 0, 1, 2, ... in order, then finish().
/// Until finish() has renamed the manifest into place the directory holds no sequence.toml, so
/// a crash leaves a directory read_sequence() refuses (manifest_not_found), never a partial
/// sequence. Blocking: every call writes files (add_view two to four, finish the manifest plus
/// fsync). Used by the renderer tool and by the firmware's recorder; not real-time.
class SequenceWriter {
 public:
  /// Creates `directory` (and its parents) for a new sequence. Errors: already_exists (it holds
  /// a manifest), invalid_argument (header values out of the format's ranges), io_error.
  [[nodiscard]] static SequenceResult<SequenceWriter> create(std::filesystem::path directory,
                                                             SequenceHeader header,
                                                             SequenceWriterOptions options = {});

  /// Writes the images of `view` and records its metadata. `view.index` must equal the number
  /// of views added so far. Empty image/ground-truth file names are filled in by the writer
  /// ("view-003-left.png", "view-003-left-disparity.pfm", ...); given names must be relative
  /// file names without "..". Errors: invalid_argument (index out of order, image size not the
  /// rig's, non-finite metadata, finish() already called), io_error.
  [[nodiscard]] SequenceResult<void> add_view(SequenceView view, const SequenceViewImages& images);

  /// Writes the manifest to a temporary file, syncs it, validates it with the reader, and
  /// renames it to sequence.toml (then syncs the directory). Returns the sequence as read back.
  /// Errors: invalid_argument (no views, or the reader rejects the manifest: its error is
  /// returned as found), io_error. After success the writer accepts no more calls.
  [[nodiscard]] SequenceResult<Sequence> finish();

  [[nodiscard]] const std::filesystem::path& directory() const noexcept { return directory_; }
  [[nodiscard]] int view_count() const noexcept { return static_cast<int>(views_.size()); }

 private:
  SequenceWriter(std::filesystem::path directory, SequenceHeader header,
                 SequenceWriterOptions options)
      : directory_(std::move(directory)), header_(std::move(header)), options_(options) {}

  std::filesystem::path directory_;
  SequenceHeader header_;
  SequenceWriterOptions options_;
  std::vector<SequenceView> views_;
  bool finished_ = false;
};

/// The manifest text of `header` and `views` exactly as the writer stores it (TOML, keys in the
/// documented order, floats in shortest round-trip form). Precondition: finite values.
[[nodiscard]] std::string format_manifest(const SequenceHeader& header,
                                          const std::vector<SequenceView>& views);

}  // namespace marvel::sim
