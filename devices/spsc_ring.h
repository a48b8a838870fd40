// A lock-free single-producer single-consumer ring (one reader thread -> the VR loop): a
// power-of-two array of preallocated slots, head and tail as acquire/release atomics. A full ring
// drops the newest item and counts it (the consumer records the count as a gap), so the producer
// never blocks and never allocates.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vrg {

template <typename T>
class SpscRing {
 public:
  // `capacity` is rounded up to a power of two (at least 2).
  explicit SpscRing(size_t capacity) {
    size_t n = 2;
    while (n < capacity) n <<= 1;
    slots_.resize(n);
    mask_ = n - 1;
  }
  size_t capacity() const { return slots_.size(); }

  // Producer side. False (and counted) when full.
  bool TryPush(const T& item) {
    const uint64_t head = head_.load(std::memory_order_relaxed);
    const uint64_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= slots_.size()) {
      overflow_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[head & mask_] = item;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer side. False when empty.
  bool TryPop(T* item) {
    const uint64_t tail = tail_.load(std::memory_order_relaxed);
    const uint64_t head = head_.load(std::memory_order_acquire);
    if (tail == head) return false;
    *item = slots_[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Items dropped because the ring was full (either side may read it).
  uint64_t overflow() const { return overflow_.load(std::memory_order_relaxed); }

 private:
  std::vector<T> slots_;
  size_t mask_ = 1;
  alignas(64) std::atomic<uint64_t> head_{0};  // next slot to write (producer)
  alignas(64) std::atomic<uint64_t> tail_{0};  // next slot to read (consumer)
  std::atomic<uint64_t> overflow_{0};
};

}  // namespace vrg
