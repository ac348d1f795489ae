// In-memory hal::Storage with fault injection (full medium, I/O errors, power loss mid-write).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "marvel/hal/storage.hpp"

namespace marvel::sim {

/// Blobs held in memory. Models a medium of `capacity_bytes` (sum of blob sizes).
/// Fault switches act on the next replace() only:
///  - fail_next_replace(e): returns e, leaves the old blob untouched;
///  - lose_power_during_next_replace(): the write "tears": the call reports io_error and the
///    store keeps the complete old contents (what atomic replacement guarantees).
class MemoryStorage final : public hal::Storage {
 public:
  explicit MemoryStorage(std::size_t capacity_bytes = 64u << 20) : capacity_(capacity_bytes) {}

  hal::Result<void> replace(std::string_view name, std::span<const std::byte> data) override;
  [[nodiscard]] hal::Result<std::size_t> size(std::string_view name) const override;
  hal::Result<std::size_t> read(std::string_view name, std::span<std::byte> out) const override;
  hal::Result<void> remove(std::string_view name) override;

  void fail_next_replace(hal::Error error) {
    injected_ = error;
    has_injected_ = true;
  }
  void lose_power_during_next_replace() { tear_next_ = true; }
  [[nodiscard]] std::uint64_t replace_count() const noexcept { return replaces_; }

 private:
  std::size_t capacity_;
  std::map<std::string, std::vector<std::byte>, std::less<>> blobs_;
  hal::Error injected_ = hal::Error::io_error;
  bool has_injected_ = false;
  bool tear_next_ = false;
  std::uint64_t replaces_ = 0;
};

}  // namespace marvel::sim
