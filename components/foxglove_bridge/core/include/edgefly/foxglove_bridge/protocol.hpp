// The Foxglove WebSocket protocol, version 1 (subprotocol "foxglove.websocket.v1",
// github.com/foxglove/ws-protocol docs/spec.md), server side, as far as a live view of a vehicle
// needs it: serverInfo, advertise, status, the client's subscribe/unsubscribe, and binary
// message-data frames. Text messages are JSON (nlohmann-json); no sockets here (the node has them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace edgefly::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";
inline constexpr std::uint8_t kMessageDataOpcode = 0x01;  // server -> client binary frame
inline constexpr std::size_t kMessageDataHeader = 1 + 4 + 8;  // opcode, subscription id, receive time

enum class StatusLevel { kInfo = 0, kWarning = 1, kError = 2 };

/// One advertised channel: a DDS topic with its ROS 2 name, encoding and schema.
struct Channel {
  std::uint32_t id = 0;
  std::string topic;            // "/uav1/odometry"
  std::string encoding;         // "cdr"
  std::string schema_name;      // "nav_msgs/msg/Odometry"
  std::string schema;           // the ros2msg definition
  std::string schema_encoding;  // "ros2msg"
};

/// {"op":"serverInfo",...}: no capabilities (the bridge only publishes), cdr as its encoding.
std::string server_info(const std::string& name, const std::string& session_id,
                        const std::map<std::string, std::string>& metadata);
std::string advertise(const std::vector<Channel>& channels);
std::string status(StatusLevel level, const std::string& message);

/// A client's text message, parsed and checked.
struct ClientMessage {
  enum class Kind { kSubscribe, kUnsubscribe, kUnsupported, kInvalid };
  Kind kind = Kind::kInvalid;
  std::string op;                                              // as sent ("" if none)
  std::vector<std::pair<std::uint32_t, std::uint32_t>> subscribe;  // (subscription id, channel id)
  std::vector<std::uint32_t> unsubscribe;                      // subscription ids
  std::string error;                                           // kInvalid / kUnsupported: why, for a status reply
};
/// Parses a text frame. Never throws: bad JSON, a missing or mistyped field or an id out of uint32
/// range is kInvalid with the field named; an op this server does not offer is kUnsupported.
ClientMessage parse_client_message(const std::string& text);

/// Appends a message-data frame to `out` (cleared first): opcode 0x01, subscription id (uint32 LE),
/// receive time in ns since the epoch (uint64 LE), then the message's serialized bytes unchanged.
void message_data(std::uint32_t subscription_id, std::uint64_t receive_time_ns, const std::uint8_t* data,
                  std::size_t size, std::string& out);

}  // namespace edgefly::foxglove
