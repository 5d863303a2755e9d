// One client's state in the bridge: its subscriptions (client-chosen ids -> channels) and its send
// queue, bounded in messages and bytes. When a client reads slower than the vehicle publishes, the
// oldest queued messages are dropped and counted (a live view wants the newest); the DDS callback
// that feeds the queue never waits for a client.
#pragma once

#include "edgefly/foxglove_bridge/protocol.hpp"

#include <cstdint>
#include <deque>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace edgefly::foxglove {

struct SessionLimits {
  std::size_t max_queued_messages = 1000;      // per client
  std::size_t max_queued_bytes = 8u << 20;     // per client
};

class Session {
 public:
  explicit Session(const SessionLimits& limits) : limits_(limits) {}

  /// Applies a subscribe/unsubscribe; returns the status messages to send back (one per refused
  /// item: unknown channel, subscription id in use or unknown, an unsupported op, invalid JSON).
  std::vector<std::string> apply(const ClientMessage& m, const std::set<std::uint32_t>& channels);
  /// The subscription id of `channel`, or nullptr if the client is not subscribed to it.
  const std::uint32_t* subscription_of(std::uint32_t channel) const;
  std::size_t subscriptions() const { return by_subscription_.size(); }

  /// Queues a frame; drops the oldest frames (counted) to stay within the limits. A frame larger
  /// than max_queued_bytes alone is dropped itself. Returns false if `frame` itself was dropped.
  bool enqueue(std::string frame);
  /// Takes the oldest frame; false when empty.
  bool dequeue(std::string& frame);
  std::size_t queued_messages() const { return queue_.size(); }
  std::size_t queued_bytes() const { return queued_bytes_; }
  std::uint64_t dropped() const { return dropped_; }

 private:
  SessionLimits limits_;
  std::map<std::uint32_t, std::uint32_t> by_subscription_;  // subscription id -> channel
  std::map<std::uint32_t, std::uint32_t> by_channel_;       // channel -> subscription id
  std::deque<std::string> queue_;
  std::size_t queued_bytes_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace edgefly::foxglove
