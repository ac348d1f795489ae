// Reading and validating a recorded sequence directory (docs/sequence-format.md).
#pragma once

#include <filesystem>

#include "marvel/sim/sequence/sequence.hpp"
#include "marvel/sim/sequence/sequence_error.hpp"

namespace marvel::sim {

struct ReadSequenceOptions {
  /// Also read the header of every image and ground-truth file and check its size against the
  /// rig (bad_image, inconsistent). Existence is always checked (missing_file).
  bool check_image_headers = true;
};

/// Reads `directory`/sequence.toml and validates every key (types, ranges, unknown keys,
/// view_count, unique indices, referenced files). Returns the first problem found, naming the
/// file, line, column and dotted key. Blocking: reads the manifest (and image headers).
[[nodiscard]] SequenceResult<Sequence> read_sequence(const std::filesystem::path& directory,
                                                     const ReadSequenceOptions& options = {});

/// The same for a manifest file at another path (e.g. the writer's temporary file); file names
/// in it are taken relative to `directory`.
[[nodiscard]] SequenceResult<Sequence> read_sequence_manifest(
    const std::filesystem::path& manifest, const std::filesystem::path& directory,
    const ReadSequenceOptions& options = {});

}  // namespace marvel::sim
