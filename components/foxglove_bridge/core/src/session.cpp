// One client's subscriptions and bounded send queue (see session.hpp).
#include "edgefly/foxglove_bridge/session.hpp"

namespace edgefly::foxglove {

std::vector<std::string> Session::apply(const ClientMessage& m, const std::set<std::uint32_t>& channels) {
  std::vector<std::string> replies;
  switch (m.kind) {
    case ClientMessage::Kind::kInvalid:
      replies.push_back(status(StatusLevel::kError, "invalid message: " + m.error));
      break;
    case ClientMessage::Kind::kUnsupported:
      replies.push_back(status(StatusLevel::kWarning, m.error));
      break;
    case ClientMessage::Kind::kSubscribe:
      for (const auto& [id, channel] : m.subscribe) {
        if (!channels.count(channel)) {
          replies.push_back(status(StatusLevel::kWarning, "subscribe: channel " + std::to_string(channel) +
                                                              " is not advertised"));
        } else if (by_subscription_.count(id)) {
          replies.push_back(status(StatusLevel::kError, "subscribe: subscription id " + std::to_string(id) +
                                                            " is already in use"));
        } else if (by_channel_.count(channel)) {
          replies.push_back(status(StatusLevel::kWarning, "subscribe: already subscribed to channel " +
                                                              std::to_string(channel) + " (subscription " +
                                                              std::to_string(by_channel_.at(channel)) + ")"));
        } else {
          by_subscription_[id] = channel;
          by_channel_[channel] = id;
        }
      }
      break;
    case ClientMessage::Kind::kUnsubscribe:
      for (const auto id : m.unsubscribe) {
        const auto it = by_subscription_.find(id);
        if (it == by_subscription_.end()) {
          replies.push_back(status(StatusLevel::kWarning, "unsubscribe: no subscription " + std::to_string(id)));
          continue;
        }
        by_channel_.erase(it->second);
        by_subscription_.erase(it);
      }
      break;
  }
  return replies;
}

const std::uint32_t* Session::subscription_of(std::uint32_t channel) const {
  const auto it = by_channel_.find(channel);
  return it == by_channel_.end() ? nullptr : &it->second;
}

bool Session::enqueue(std::string frame) {
  if (frame.size() > limits_.max_queued_bytes || limits_.max_queued_messages == 0) {
    ++dropped_;
    return false;
  }
  while (!queue_.empty() &&
         (queue_.size() + 1 > limits_.max_queued_messages || queued_bytes_ + frame.size() > limits_.max_queued_bytes)) {
    queued_bytes_ -= queue_.front().size();
    queue_.pop_front();
    ++dropped_;
  }
  queued_bytes_ += frame.size();
  queue_.push_back(std::move(frame));
  return true;
}

bool Session::dequeue(std::string& frame) {
  if (queue_.empty()) return false;
  frame = std::move(queue_.front());
  queue_.pop_front();
  queued_bytes_ -= frame.size();
  return true;
}

}  // namespace edgefly::foxglove
