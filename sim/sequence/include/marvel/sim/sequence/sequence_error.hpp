// Errors of reading and writing recorded sequences: what went wrong, in which file, line and key.
#pragma once

#include <cstdint>
#include <expected>
#include <string>
#include <string_view>

namespace marvel::sim {

/// What is wrong with a sequence (or a writer call). Stable: tools and tests match on these.
enum class SequenceErrorCode : std::uint8_t {
  manifest_not_found,   ///< The directory has no readable sequence.toml (absent or incomplete).
  parse_error,          ///< The manifest is not valid TOML (line/column from the TOML parser).
  unsupported_version,  ///< format_version is missing, not an integer, or not 1.
  unknown_key,          ///< A key the format does not define.
  wrong_type,           ///< A value of the wrong TOML type (a float where an integer belongs...).
  missing_key,          ///< A required key or table is absent (position: the enclosing table).
  out_of_range,         ///< A number outside the key's documented range.
  invalid_value,        ///< A value of the right type that is not allowed (unknown mode, a file
                        ///< name that is absolute or leaves the directory, an empty string).
  view_count_mismatch,  ///< view_count disagrees with the number of [[view]] tables.
  duplicate_index,      ///< Two views carry the same index.
  missing_file,         ///< A named image or ground-truth file does not exist.
  bad_image,            ///< A named image file exists but its header cannot be read.
  inconsistent,         ///< Values that are each valid but contradict each other (image size
                        ///< not the rig's, odometry in some views only, timestamps going back).
  invalid_argument,     ///< Writer: a call with bad data (wrong image size, index out of order).
  already_exists,       ///< Writer: the directory already holds a manifest.
  io_error,             ///< Writer: a file could not be created, written, synced or renamed.
};

/// Stable identifier of a code, e.g. "duplicate_index".
[[nodiscard]] std::string_view to_string(SequenceErrorCode code) noexcept;

/// One error of a sequence.
struct SequenceError {
  SequenceErrorCode code = SequenceErrorCode::parse_error;
  std::string file;          ///< The file concerned, as the caller's path named it.
  std::uint32_t line = 0;    ///< 1-based; 0 when the error has no position.
  std::uint32_t column = 0;  ///< 1-based; 0 when the error has no position.
  std::string key;           ///< Dotted key, e.g. "view[3].left_image"; empty when none applies.
  std::string message;       ///< What is wrong, e.g. "2 (first used at line 9)".

  /// One line in the compiler style:
  /// `seq/sequence.toml:31:1: view[3].index: duplicate_index: 2 (first used at line 9)`.
  /// Without a position the `:line:column` part is left out; without a key the key part.
  [[nodiscard]] std::string describe() const;
};

template <class T>
using SequenceResult = std::expected<T, SequenceError>;

}  // namespace marvel::sim
