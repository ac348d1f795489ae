// Internal: durable whole-file writes and directory syncs for the sequence writer (POSIX).
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>

namespace marvel::sim::detail {

/// Creates or truncates `path`, writes all of `bytes`, fsyncs (when `sync`) and closes it. On
/// failure removes the partial file and returns the reason ("write: No space left on device");
/// "" on success.
[[nodiscard]] std::string write_file_synced(const std::filesystem::path& path,
                                            std::span<const std::byte> bytes, bool sync = true);

/// fsyncs the directory so renames and new entries in it are durable; "" on success.
[[nodiscard]] std::string sync_directory(const std::filesystem::path& directory);

}  // namespace marvel::sim::detail
