#pragma once
/// @file
/// A single-producer single-consumer ring of fixed capacity: the 1 kHz loop pushes joint states
/// and the camera thread drains them, with no lock and no allocation on either side. A full
/// ring drops the new item (counted): the tracker then interpolates over a gap.

#include <array>
#include <atomic>
#include <cstddef>

namespace samfov::teleop {

template <typename T, std::size_t N>
class SpscRing {
  static_assert((N & (N - 1)) == 0, "N must be a power of two");

 public:
  /// Producer side. False (and counted) when full.
  bool push(const T& item) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= N) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    items_[head & (N - 1)] = item;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  /// Consumer side. False when empty.
  bool pop(T* item) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    *item = items_[tail & (N - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  long dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::array<T, N> items_{};
  std::atomic<std::size_t> head_{0}, tail_{0};
  std::atomic<long> dropped_{0};
};

}  // namespace samfov::teleop
