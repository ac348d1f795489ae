// In-process CAN bus: endpoints exchange frames through fixed queues.
#include "marvel/drivers/can/loopback_bus.hpp"

namespace marvel::drivers::can {

hal::Result<void> LoopbackEndpoint::send(const CanFrame& frame) {
  if (!frame.valid()) {
    ++counters_.tx_errors;
    return std::unexpected(hal::Error::invalid_argument);
  }
  if (medium_.bus_off()) {
    ++counters_.tx_errors;
    return std::unexpected(hal::Error::fault);
  }
  ++counters_.tx_frames;
  medium_.broadcast(*this, frame);
  return {};
}

hal::Result<bool> LoopbackEndpoint::receive(CanFrame& out) {
  if (!queue_.pop(out)) return false;
  ++counters_.rx_frames;
  return true;
}

hal::Result<void> LoopbackEndpoint::add_filter(const CanFilter& filter) {
  return filters_.add(filter);
}

CanBusState LoopbackEndpoint::state() const noexcept {
  if (medium_.bus_off()) return CanBusState::bus_off;
  return medium_.error_passive() ? CanBusState::error_passive : CanBusState::error_active;
}

void LoopbackEndpoint::deliver(const CanFrame& frame) noexcept {
  if (!filters_.accepts(frame)) {
    ++counters_.filtered;
  } else if (!queue_.push(frame)) {
    ++counters_.dropped;
    ++counters_.overruns;
  }
}

LoopbackEndpoint* LoopbackBus::endpoint() {
  if (endpoints_.size() >= kMaxEndpoints) return nullptr;
  endpoints_.push_back(std::unique_ptr<LoopbackEndpoint>(new LoopbackEndpoint(*this)));
  return endpoints_.back().get();
}

void LoopbackBus::set_bus_off(bool off) noexcept {
  if (off == bus_off_) return;
  bus_off_ = off;
  for (auto& endpoint : endpoints_) {
    if (off) {
      ++endpoint->counters_.bus_off;
      ++endpoint->counters_.rx_errors;
    } else {
      ++endpoint->counters_.restarts;
    }
  }
}

void LoopbackBus::set_error_passive(bool passive) noexcept {
  if (passive == error_passive_) return;
  error_passive_ = passive;
  if (!passive) return;
  for (auto& endpoint : endpoints_) {
    ++endpoint->counters_.error_passive;
    ++endpoint->counters_.rx_errors;
  }
}

void LoopbackBus::broadcast(const LoopbackEndpoint& sender, const CanFrame& frame) noexcept {
  if (silent_) return;
  for (auto& endpoint : endpoints_) {
    if (endpoint.get() != &sender) endpoint->deliver(frame);
  }
}

}  // namespace marvel::drivers::can
