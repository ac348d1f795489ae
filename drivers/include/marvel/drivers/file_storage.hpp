// hal::Storage over a directory of files, with crash-safe atomic replacement.
#pragma once

#include <string>

#include "marvel/hal/storage.hpp"

namespace marvel::drivers {

/// Blobs are files `<dir>/<name>`. replace() writes `<dir>/.<name>.tmp`, fsyncs it, renames it
/// over the old file and fsyncs the directory, so a power loss leaves the old or the new blob.
/// Stale temporary files from an interrupted replace are ignored and overwritten.
class FileStorage final : public hal::Storage {
 public:
  /// Opens (creating if needed, mode 0755) the directory. Errors: io_error, invalid_argument.
  static hal::Result<FileStorage> open(std::string directory);

  hal::Result<void> replace(std::string_view name, std::span<const std::byte> data) override;
  [[nodiscard]] hal::Result<std::size_t> size(std::string_view name) const override;
  hal::Result<std::size_t> read(std::string_view name, std::span<std::byte> out) const override;
  hal::Result<void> remove(std::string_view name) override;

  [[nodiscard]] const std::string& directory() const noexcept { return directory_; }

 private:
  explicit FileStorage(std::string directory) : directory_(std::move(directory)) {}
  [[nodiscard]] std::string path_of(std::string_view name) const;
  std::string directory_;
};

}  // namespace marvel::drivers
