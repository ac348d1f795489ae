// HAL interface: persistent storage of named blobs with atomic replacement.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>

#include "marvel/hal/error.hpp"

namespace marvel::hal {

/// A flat namespace of named blobs that survives power loss.
///
/// Names: 1-64 characters of [A-Za-z0-9._-], not starting with '.'; others give
/// invalid_argument. Contract of replace(): after it returns success the new contents are
/// durable; if power is lost during it, a later read() returns either the complete old or the
/// complete new contents, never a mix. Blocking (may take milliseconds on flash).
class Storage {
 public:
  virtual ~Storage() = default;

  /// Atomically replaces (or creates) `name` with `data`. Errors: invalid_argument, no_space,
  /// io_error.
  virtual Result<void> replace(std::string_view name, std::span<const std::byte> data) = 0;

  /// Size in bytes of `name`. Errors: not_found, invalid_argument, io_error.
  [[nodiscard]] virtual Result<std::size_t> size(std::string_view name) const = 0;

  /// Reads all of `name` into `out` and returns its size. Errors: not_found, no_space (out is
  /// smaller than the blob; nothing is read), invalid_argument, io_error.
  virtual Result<std::size_t> read(std::string_view name, std::span<std::byte> out) const = 0;

  /// Removes `name`; removing a missing name succeeds. Errors: invalid_argument, io_error.
  virtual Result<void> remove(std::string_view name) = 0;
};

/// Whether `name` is a valid blob name (see Storage).
[[nodiscard]] bool is_valid_blob_name(std::string_view name) noexcept;

}  // namespace marvel::hal
