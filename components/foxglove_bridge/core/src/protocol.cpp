// Foxglove WebSocket protocol v1 messages (see protocol.hpp).
#include "edgefly/foxglove_bridge/protocol.hpp"

#include <nlohmann/json.hpp>

#include <limits>

namespace edgefly::foxglove {

std::string server_info(const std::string& name, const std::string& session_id,
                        const std::map<std::string, std::string>& metadata) {
  nlohmann::json j = {{"op", "serverInfo"},
                      {"name", name},
                      {"capabilities", nlohmann::json::array()},
                      {"supportedEncodings", {"cdr"}},
                      {"metadata", metadata},
                      {"sessionId", session_id}};
  return j.dump();
}

std::string advertise(const std::vector<Channel>& channels) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : channels)
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  return nlohmann::json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string status(StatusLevel level, const std::string& message) {
  return nlohmann::json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}.dump();
}

namespace {

bool uint32_field(const nlohmann::json& o, const char* key, std::uint32_t& out, std::string& error,
                  const std::string& where) {
  const auto it = o.find(key);
  if (it == o.end() || !it->is_number_integer() || it->get<std::int64_t>() < 0 ||
      it->get<std::int64_t>() > std::numeric_limits<std::uint32_t>::max()) {
    error = where + "." + key + " must be an integer in [0, 4294967295]";
    return false;
  }
  out = static_cast<std::uint32_t>(it->get<std::int64_t>());
  return true;
}

}  // namespace

ClientMessage parse_client_message(const std::string& text) {
  ClientMessage m;
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    m.error = "not a JSON object";
    return m;
  }
  const auto op = j.find("op");
  if (op == j.end() || !op->is_string()) {
    m.error = "op must be a string";
    return m;
  }
  m.op = op->get<std::string>();
  if (m.op == "subscribe") {
    const auto subs = j.find("subscriptions");
    if (subs == j.end() || !subs->is_array()) {
      m.error = "subscribe: subscriptions must be an array";
      return m;
    }
    for (std::size_t i = 0; i < subs->size(); ++i) {
      const auto& s = (*subs)[i];
      const std::string where = "subscribe: subscriptions[" + std::to_string(i) + "]";
      std::uint32_t id = 0, channel = 0;
      if (!s.is_object()) {
        m.error = where + " must be an object";
        return m;
      }
      if (!uint32_field(s, "id", id, m.error, where) || !uint32_field(s, "channelId", channel, m.error, where)) return m;
      m.subscribe.emplace_back(id, channel);
    }
    m.kind = ClientMessage::Kind::kSubscribe;
    return m;
  }
  if (m.op == "unsubscribe") {
    const auto ids = j.find("subscriptionIds");
    if (ids == j.end() || !ids->is_array()) {
      m.error = "unsubscribe: subscriptionIds must be an array";
      return m;
    }
    for (std::size_t i = 0; i < ids->size(); ++i) {
      const auto& v = (*ids)[i];
      if (!v.is_number_integer() || v.get<std::int64_t>() < 0 ||
          v.get<std::int64_t>() > std::numeric_limits<std::uint32_t>::max()) {
        m.error = "unsubscribe: subscriptionIds[" + std::to_string(i) + "] must be an integer in [0, 4294967295]";
        return m;
      }
      m.unsubscribe.push_back(static_cast<std::uint32_t>(v.get<std::int64_t>()));
    }
    m.kind = ClientMessage::Kind::kUnsubscribe;
    return m;
  }
  m.kind = ClientMessage::Kind::kUnsupported;
  m.error = "op '" + m.op + "' is not supported by this server (it offers subscribe and unsubscribe only)";
  return m;
}

void message_data(std::uint32_t subscription_id, std::uint64_t receive_time_ns, const std::uint8_t* data,
                  std::size_t size, std::string& out) {
  out.clear();
  out.reserve(kMessageDataHeader + size);
  out.push_back(static_cast<char>(kMessageDataOpcode));
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((subscription_id >> (8 * i)) & 0xFF));
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((receive_time_ns >> (8 * i)) & 0xFF));
  out.append(reinterpret_cast<const char*>(data), size);
}

}  // namespace edgefly::foxglove
