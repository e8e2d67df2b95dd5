// Copyright the hil_bench authors.
//
// An in-process CAN bus: two endpoints joined by two fixed-capacity rings, one
// per direction, no heap. hil-sim runs the firmware task on one end and the
// plant loop on the other, through the same codec as the real bus; tests use
// it as the CanBus fake.
//
// Each ring is single-producer/single-consumer and lock-free, so the two ends
// may also live on two threads (each endpoint's own counters are touched only
// by the thread that uses that endpoint). WaitReadable never sleeps: with the
// peer in the same thread nothing could arrive while it waited.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>

#include "common/protocol/can_frame.hpp"
#include "common/bus/can_bus.hpp"

namespace hil::bus {

/// Fixed-capacity SPSC queue of frames.
template <std::size_t kCapacity>
class FrameRing {
  static_assert(kCapacity >= 1, "a ring holds at least one frame");

 public:
  /// Producer side. False if full.
  bool Push(const protocol::CanFrame& frame) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t next = Next(head);
    if (next == tail_.load(std::memory_order_acquire)) return false;
    slots_[head] = frame;
    head_.store(next, std::memory_order_release);
    return true;
  }

  /// Consumer side. False if empty.
  bool Pop(protocol::CanFrame& frame) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    frame = slots_[tail];
    tail_.store(Next(tail), std::memory_order_release);
    return true;
  }

  bool Empty() const {
    return tail_.load(std::memory_order_acquire) == head_.load(std::memory_order_acquire);
  }

  static constexpr std::size_t capacity() { return kCapacity; }

 private:
  static constexpr std::size_t Next(std::size_t i) { return i + 1 == kCapacity + 1 ? 0 : i + 1; }

  // One slot more than the capacity tells full from empty.
  std::array<protocol::CanFrame, kCapacity + 1> slots_{};
  std::atomic<std::size_t> head_{0};  // next slot to write (producer)
  std::atomic<std::size_t> tail_{0};  // next slot to read (consumer)
};

/// Receive time stamps for a MemoryBus: any clock, as a plain function
/// pointer (no std::function). Returns [ns].
using TimestampFn = uint64_t (*)(void* context);

template <std::size_t kCapacity = 64, std::size_t kMaxFilters = 8>
class MemoryBus {
  using Ring = FrameRing<kCapacity>;

 public:
  class Endpoint final : public CanBus {
   public:
    Endpoint(Ring& rx, Ring& tx) : rx_(rx), tx_(tx) {}

    /// Only frames matching one of the filters are received; no filters (the
    /// default) receives everything. More than kMaxFilters: false, unchanged.
    [[nodiscard]] bool SetFilters(const IdFilter* filters, std::size_t count) {
      if (count > kMaxFilters) return false;
      for (std::size_t i = 0; i < count; ++i) filters_[i] = filters[i];
      filter_count_ = count;
      return true;
    }

    /// Stamps received frames from this clock (default: the sender's value).
    void SetTimestampSource(TimestampFn now_ns, void* context) {
      now_ns_ = now_ns;
      now_context_ = context;
    }

   private:
    bool DoReceive(protocol::CanFrame& frame) override {
      protocol::CanFrame candidate;
      while (rx_.Pop(candidate)) {
        if (!Accepts(candidate.id)) continue;  // as a kernel filter: unseen, uncounted
        if (now_ns_ != nullptr) candidate.rx_timestamp_ns = now_ns_(now_context_);
        frame = candidate;
        ++stats_.rx;
        return true;
      }
      return false;
    }

    bool DoSend(const protocol::CanFrame& frame) override {
      if (!IsValidClassicFrame(frame)) {
        ++stats_.tx_errors;
        return false;
      }
      if (!tx_.Push(frame)) {
        ++stats_.tx_dropped_enobufs;
        return false;
      }
      ++stats_.tx;
      return true;
    }

    bool DoWaitReadable(int64_t /*timeout_ns*/) override { return !rx_.Empty(); }

    BusStats DoStats() const override { return stats_; }

    bool Accepts(uint32_t id) const {
      if (filter_count_ == 0) return true;
      for (std::size_t i = 0; i < filter_count_; ++i) {
        if ((id & filters_[i].mask) == (filters_[i].id & filters_[i].mask)) return true;
      }
      return false;
    }

    Ring& rx_;
    Ring& tx_;
    std::array<IdFilter, kMaxFilters> filters_{};
    std::size_t filter_count_ = 0;
    TimestampFn now_ns_ = nullptr;
    void* now_context_ = nullptr;
    BusStats stats_{};
  };

  MemoryBus() = default;
  MemoryBus(const MemoryBus&) = delete;
  MemoryBus& operator=(const MemoryBus&) = delete;

  /// The two ends. By convention a() is the firmware's, b() the plant's.
  Endpoint& a() { return a_; }
  Endpoint& b() { return b_; }

  static constexpr std::size_t capacity() { return kCapacity; }

 private:
  Ring a_to_b_;
  Ring b_to_a_;
  Endpoint a_{b_to_a_, a_to_b_};
  Endpoint b_{a_to_b_, b_to_a_};
};

}  // namespace hil::bus
