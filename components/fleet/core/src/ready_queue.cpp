// Earliest-deadline-first run queue (see ready_queue.hpp).
#include "edgefly/fleet/ready_queue.hpp"

#include <algorithm>

namespace edgefly::fleet {

// std heaps are max-heaps: "less" means the later deadline (ties: the higher slot).
bool ReadyQueue::later(const Item& a, const Item& b) {
  return a.key_ns > b.key_ns || (a.key_ns == b.key_ns && a.slot > b.slot);
}

ReadyQueue::ReadyQueue(std::size_t capacity) : capacity_(capacity) { heap_.reserve(capacity); }

bool ReadyQueue::push(int slot, TimeNs key_ns) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (heap_.size() >= capacity_ || closed_) return false;
    heap_.push_back({key_ns, slot});
    std::push_heap(heap_.begin(), heap_.end(), later);
  }
  cv_.notify_one();
  return true;
}

std::optional<int> ReadyQueue::pop(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!cv_.wait_for(lock, timeout, [&] { return closed_ || !heap_.empty(); }) || closed_) return std::nullopt;
  std::pop_heap(heap_.begin(), heap_.end(), later);
  const int slot = heap_.back().slot;
  heap_.pop_back();
  return slot;
}

void ReadyQueue::close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  cv_.notify_all();
}

std::size_t ReadyQueue::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return heap_.size();
}

}  // namespace edgefly::fleet
