// In-memory storage with fault injection.
#include "marvel/sim/memory_storage.hpp"

#include <algorithm>

namespace marvel::sim {

hal::Result<void> MemoryStorage::replace(std::string_view name, std::span<const std::byte> data) {
  if (!hal::is_valid_blob_name(name)) return std::unexpected(hal::Error::invalid_argument);
  if (has_injected_) {
    has_injected_ = false;
    return std::unexpected(injected_);
  }
  if (tear_next_) {
    tear_next_ = false;
    return std::unexpected(hal::Error::io_error);
  }
  std::size_t used = 0;
  for (const auto& [key, blob] : blobs_) {
    if (key != name) used += blob.size();
  }
  if (used + data.size() > capacity_) return std::unexpected(hal::Error::no_space);
  blobs_[std::string(name)] = std::vector<std::byte>(data.begin(), data.end());
  ++replaces_;
  return {};
}

hal::Result<std::size_t> MemoryStorage::size(std::string_view name) const {
  if (!hal::is_valid_blob_name(name)) return std::unexpected(hal::Error::invalid_argument);
  const auto it = blobs_.find(name);
  if (it == blobs_.end()) return std::unexpected(hal::Error::not_found);
  return it->second.size();
}

hal::Result<std::size_t> MemoryStorage::read(std::string_view name,
                                             std::span<std::byte> out) const {
  if (!hal::is_valid_blob_name(name)) return std::unexpected(hal::Error::invalid_argument);
  const auto it = blobs_.find(name);
  if (it == blobs_.end()) return std::unexpected(hal::Error::not_found);
  if (it->second.size() > out.size()) return std::unexpected(hal::Error::no_space);
  std::copy(it->second.begin(), it->second.end(), out.begin());
  return it->second.size();
}

hal::Result<void> MemoryStorage::remove(std::string_view name) {
  if (!hal::is_valid_blob_name(name)) return std::unexpected(hal::Error::invalid_argument);
  const auto it = blobs_.find(name);
  if (it != blobs_.end()) blobs_.erase(it);
  return {};
}

}  // namespace marvel::sim
