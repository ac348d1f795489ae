// The single overflow policy of the core: bounded sequences that keep what fits and count the rest.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>

namespace marvel::core {

/// A non-owning, bounded output sequence over caller-owned storage.
///
/// This class *is* the overflow policy of the project: a push beyond capacity never writes
/// out of bounds, never throws and never aborts; the item is dropped and `dropped()` counts it.
/// Stages take `Bounded<T>&` for outputs so they do not depend on the capacity, and report the
/// drop count so the caller can surface it (telemetry, boot report, tests).
template <class T>
class Bounded {
 public:
  constexpr explicit Bounded(std::span<T> storage) noexcept
      : data_(storage.data()), capacity_(storage.size()) {}

  Bounded(const Bounded&) = delete;
  Bounded& operator=(const Bounded&) = delete;

  /// Appends `item` if there is room; otherwise counts one drop. Returns whether it was kept.
  constexpr bool push(const T& item) noexcept {
    if (size_ < capacity_) {
      data_[size_++] = item;
      return true;
    }
    ++dropped_;
    return false;
  }

  /// Constructs in place if there is room; returns the new item or nullptr (counted as a drop).
  template <class... Args>
  constexpr T* emplace(Args&&... args) noexcept {
    if (size_ < capacity_) {
      data_[size_] = T{std::forward<Args>(args)...};
      return &data_[size_++];
    }
    ++dropped_;
    return nullptr;
  }

  /// Counts `n` items the producer could not even attempt to store (e.g. it stopped early).
  constexpr void count_dropped(std::uint32_t n) noexcept { dropped_ += n; }

  /// Removes items from the end, keeping the first `n` (no-op if n >= size()).
  constexpr void truncate(std::size_t n) noexcept {
    if (n < size_) size_ = n;
  }

  /// Empties the sequence; the drop counter is kept (see reset()).
  constexpr void clear() noexcept { size_ = 0; }
  /// Empties the sequence and zeroes the drop counter.
  constexpr void reset() noexcept {
    size_ = 0;
    dropped_ = 0;
  }

  [[nodiscard]] constexpr std::span<T> items() noexcept { return {data_, size_}; }
  [[nodiscard]] constexpr std::span<const T> items() const noexcept { return {data_, size_}; }
  [[nodiscard]] constexpr T& operator[](std::size_t i) noexcept { return data_[i]; }
  [[nodiscard]] constexpr const T& operator[](std::size_t i) const noexcept { return data_[i]; }
  [[nodiscard]] constexpr T* begin() noexcept { return data_; }
  [[nodiscard]] constexpr T* end() noexcept { return data_ + size_; }
  [[nodiscard]] constexpr const T* begin() const noexcept { return data_; }
  [[nodiscard]] constexpr const T* end() const noexcept { return data_ + size_; }
  [[nodiscard]] constexpr std::size_t size() const noexcept { return size_; }
  [[nodiscard]] constexpr std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] constexpr bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] constexpr bool full() const noexcept { return size_ == capacity_; }
  /// Items refused since the last reset().
  [[nodiscard]] constexpr std::uint32_t dropped() const noexcept { return dropped_; }

 protected:
  // Takes the size and drop count of `other`, whose items are already in this storage; used by
  // FixedVector's copy (which copies the storage itself).
  constexpr void copy_counts(const Bounded& other) noexcept {
    size_ = other.size_;
    dropped_ = other.dropped_;
  }

 private:
  T* data_;
  std::size_t capacity_;
  std::size_t size_ = 0;
  std::uint32_t dropped_ = 0;
};

namespace detail {
template <class T, std::size_t N>
struct FixedStorage {
  std::array<T, N> storage{};
};
}  // namespace detail

/// A bounded sequence that owns its storage (capacity N fixed at compile time). Lives in an
/// arena or on the stack; never allocates. Same overflow policy as Bounded<T>, which it is.
template <class T, std::size_t N>
class FixedVector : private detail::FixedStorage<T, N>, public Bounded<T> {
  static_assert(N > 0, "a FixedVector needs a positive capacity");

 public:
  static constexpr std::size_t kCapacity = N;

  constexpr FixedVector() noexcept : Bounded<T>(std::span<T>(this->storage)) {}
  constexpr FixedVector(const FixedVector& other) noexcept
      : detail::FixedStorage<T, N>(other), Bounded<T>(std::span<T>(this->storage)) {
    this->copy_counts(other);
  }
  constexpr FixedVector& operator=(const FixedVector& other) noexcept {
    if (this != &other) {
      this->storage = other.storage;  // this Bounded already points at this->storage
      this->copy_counts(other);
    }
    return *this;
  }
};

}  // namespace marvel::core
