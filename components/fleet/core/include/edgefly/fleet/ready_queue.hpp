// The MPC fleet's run queue: vehicles whose newest odometry waits for a solve, served earliest
// deadline first (the oldest odometry stamp, i.e. the vehicle closest to missing its period).
// Each vehicle is in the queue at most once; storage is reserved up front (no allocation per push).
// Workers block on a condition variable: no busy waiting.
#pragma once

#include "edgefly/common/types.hpp"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <vector>

namespace edgefly::fleet {

class ReadyQueue {
 public:
  explicit ReadyQueue(std::size_t capacity);

  /// Queues vehicle `slot` with deadline key `key_ns` (smaller = served first). Returns false when
  /// the queue is full (a caller bug: each vehicle is queued at most once).
  bool push(int slot, TimeNs key_ns);
  /// The earliest entry, waiting up to `timeout`; nullopt on timeout or after close().
  std::optional<int> pop(std::chrono::milliseconds timeout);
  /// Wakes every waiting worker; pop() returns nullopt from then on.
  void close();
  std::size_t size() const;

 private:
  struct Item {
    TimeNs key_ns;
    int slot;
  };
  static bool later(const Item& a, const Item& b);
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Item> heap_;  // min-heap on key_ns
  std::size_t capacity_;
  bool closed_ = false;
};

}  // namespace edgefly::fleet
