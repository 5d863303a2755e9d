// Foxglove WebSocket protocol v1 messages: what the server sends is what the spec names, and
// whatever a client sends is either understood or refused with a reason (never a crash).
#include "edgefly/foxglove_bridge/protocol.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

namespace edgefly::foxglove {
namespace {

TEST(FoxgloveProtocol, ServerInfoAndAdvertiseNameTheSpecFields) {
  const auto info = nlohmann::json::parse(server_info("edgefly-foxglove-bridge", "42", {{"vehicle", "uav1"}}));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "edgefly-foxglove-bridge");
  EXPECT_TRUE(info["capabilities"].is_array());
  EXPECT_TRUE(info["capabilities"].empty());
  EXPECT_EQ(info["supportedEncodings"], nlohmann::json::array({"cdr"}));
  EXPECT_EQ(info["metadata"]["vehicle"], "uav1");
  EXPECT_EQ(info["sessionId"], "42");
  const auto adv = nlohmann::json::parse(advertise({{3, "/uav1/odometry", "cdr", "nav_msgs/msg/Odometry",
                                                     "std_msgs/Header header\n\"q\"", "ros2msg"}}));
  EXPECT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 1u);
  const auto& c = adv["channels"][0];
  EXPECT_EQ(c["id"], 3);
  EXPECT_EQ(c["topic"], "/uav1/odometry");
  EXPECT_EQ(c["encoding"], "cdr");
  EXPECT_EQ(c["schemaName"], "nav_msgs/msg/Odometry");
  EXPECT_EQ(c["schema"], "std_msgs/Header header\n\"q\"");  // escaped by the JSON library, not by hand
  EXPECT_EQ(c["schemaEncoding"], "ros2msg");
  const auto st = nlohmann::json::parse(status(StatusLevel::kWarning, "slow"));
  EXPECT_EQ(st["op"], "status");
  EXPECT_EQ(st["level"], 1);
  EXPECT_EQ(st["message"], "slow");
}

TEST(FoxgloveProtocol, MessageDataFrameIsOpcodeIdTimeThenTheBytes) {
  const std::uint8_t payload[] = {0x00, 0x01, 0x00, 0x00, 0xAB};
  std::string f = "junk";
  message_data(0x01020304u, 0x1122334455667788ull, payload, sizeof payload, f);
  ASSERT_EQ(f.size(), kMessageDataHeader + sizeof payload);
  const auto* b = reinterpret_cast<const std::uint8_t*>(f.data());
  EXPECT_EQ(b[0], 0x01);
  EXPECT_EQ(b[1], 0x04);  // little-endian subscription id
  EXPECT_EQ(b[4], 0x01);
  EXPECT_EQ(b[5], 0x88);  // little-endian receive time
  EXPECT_EQ(b[12], 0x11);
  EXPECT_EQ(std::string(f, kMessageDataHeader), std::string(reinterpret_cast<const char*>(payload), sizeof payload));
}

TEST(FoxgloveProtocol, ParsesSubscribeAndUnsubscribe) {
  auto m = parse_client_message(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":1},{"id":7,"channelId":2}]})");
  ASSERT_EQ(m.kind, ClientMessage::Kind::kSubscribe) << m.error;
  ASSERT_EQ(m.subscribe.size(), 2u);
  EXPECT_EQ(m.subscribe[1], std::make_pair(7u, 2u));
  m = parse_client_message(R"({"op":"unsubscribe","subscriptionIds":[7,0]})");
  ASSERT_EQ(m.kind, ClientMessage::Kind::kUnsubscribe) << m.error;
  EXPECT_EQ(m.unsubscribe, (std::vector<std::uint32_t>{7, 0}));
}

TEST(FoxgloveProtocol, RefusesGarbageWithTheFieldNamed) {
  const auto invalid = [](const std::string& text, const std::string& needle) {
    const auto m = parse_client_message(text);
    EXPECT_EQ(m.kind, ClientMessage::Kind::kInvalid) << text;
    EXPECT_NE(m.error.find(needle), std::string::npos) << text << " -> " << m.error;
  };
  invalid("", "not a JSON object");
  invalid("{\"op\":", "not a JSON object");
  invalid("[1,2]", "not a JSON object");
  invalid(R"({"subscriptions":[]})", "op must be a string");
  invalid(R"({"op":5})", "op must be a string");
  invalid(R"({"op":"subscribe"})", "subscriptions must be an array");
  invalid(R"({"op":"subscribe","subscriptions":[3]})", "subscriptions[0] must be an object");
  invalid(R"({"op":"subscribe","subscriptions":[{"id":1}]})", "subscriptions[0].channelId");
  invalid(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})", "subscriptions[0].id");
  invalid(R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})", "subscriptions[0].id");
  invalid(R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})", "subscriptions[0].id");
  invalid(R"({"op":"unsubscribe","subscriptionIds":["a"]})", "subscriptionIds[0]");
  const auto u = parse_client_message(R"({"op":"advertise","channels":[]})");
  EXPECT_EQ(u.kind, ClientMessage::Kind::kUnsupported);
  EXPECT_NE(u.error.find("'advertise' is not supported"), std::string::npos);
}

}  // namespace
}  // namespace edgefly::foxglove
