// An in-process CAN bus for tests: several endpoints on one medium, with fault switches.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "marvel/drivers/can/can_bus.hpp"
#include "marvel/drivers/can/fixed_queue.hpp"

namespace marvel::drivers::can {

class LoopbackBus;

/// One node's view of a LoopbackBus. A frame sent by an endpoint is delivered to every other
/// endpoint (not to itself), as on a real bus where the sender does not receive its own frame.
/// Each endpoint has a receive queue of fixed capacity; a frame arriving at a full queue is
/// dropped and counted (dropped and overruns). Software filters as CAN_RAW_FILTER.
class LoopbackEndpoint final : public CanBus {
 public:
  static constexpr std::size_t kQueueCapacity = 256;

  hal::Result<void> send(const CanFrame& frame) override;
  hal::Result<bool> receive(CanFrame& out) override;
  hal::Result<void> add_filter(const CanFilter& filter) override;
  [[nodiscard]] int poll_fd() const noexcept override { return -1; }
  [[nodiscard]] CanBusCounters counters() const noexcept override { return counters_; }
  [[nodiscard]] CanBusState state() const noexcept override;

  /// Frames waiting in the receive queue.
  [[nodiscard]] std::size_t pending() const noexcept { return queue_.size(); }

 private:
  friend class LoopbackBus;
  explicit LoopbackEndpoint(LoopbackBus& medium) noexcept : medium_(medium) {}
  void deliver(const CanFrame& frame) noexcept;

  LoopbackBus& medium_;
  FixedQueue<CanFrame, kQueueCapacity> queue_{};
  FilterSet filters_{};
  CanBusCounters counters_{};
};

/// The shared medium. Endpoints are created while setting up (allocates) and live as long as
/// the bus. Fault switches affect every endpoint.
class LoopbackBus {
 public:
  LoopbackBus() = default;
  LoopbackBus(const LoopbackBus&) = delete;
  LoopbackBus& operator=(const LoopbackBus&) = delete;

  /// A new endpoint on this bus (at most kMaxEndpoints; nullptr beyond).
  LoopbackEndpoint* endpoint();

  /// Puts the bus into bus-off (sends fail with Error::fault, state() reads bus_off, bus_off
  /// counted once per endpoint) or restarts it (state error_active, restarts counted).
  void set_bus_off(bool off) noexcept;
  [[nodiscard]] bool bus_off() const noexcept { return bus_off_; }
  /// Puts the bus into error-passive (frames still flow; state() reads error_passive, counted
  /// once per endpoint) or back to error-active. Bus-off takes precedence in state().
  void set_error_passive(bool passive) noexcept;
  [[nodiscard]] bool error_passive() const noexcept { return error_passive_; }
  /// Every frame sent after this is lost on the wire (no endpoint receives it).
  void set_silent(bool silent) noexcept { silent_ = silent; }

  static constexpr std::size_t kMaxEndpoints = 16;

 private:
  friend class LoopbackEndpoint;
  void broadcast(const LoopbackEndpoint& sender, const CanFrame& frame) noexcept;
  std::vector<std::unique_ptr<LoopbackEndpoint>> endpoints_;
  bool bus_off_ = false;
  bool error_passive_ = false;
  bool silent_ = false;
};

}  // namespace marvel::drivers::can
