// A client's subscriptions and its bounded queue: refusals carry a reason, and a slow client costs
// at most its limits (oldest dropped first, every drop counted).
#include "edgefly/foxglove_bridge/session.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

namespace edgefly::foxglove {
namespace {

const std::set<std::uint32_t> kChannels = {1, 2, 3};

TEST(FoxgloveSession, SubscribesAndUnsubscribes) {
  Session s(SessionLimits{});
  EXPECT_TRUE(s.apply(parse_client_message(R"({"op":"subscribe","subscriptions":[{"id":10,"channelId":1},{"id":11,"channelId":3}]})"),
                      kChannels).empty());
  ASSERT_NE(s.subscription_of(1), nullptr);
  EXPECT_EQ(*s.subscription_of(1), 10u);
  EXPECT_EQ(*s.subscription_of(3), 11u);
  EXPECT_EQ(s.subscription_of(2), nullptr);
  EXPECT_TRUE(s.apply(parse_client_message(R"({"op":"unsubscribe","subscriptionIds":[10]})"), kChannels).empty());
  EXPECT_EQ(s.subscription_of(1), nullptr);
  EXPECT_EQ(s.subscriptions(), 1u);
}

TEST(FoxgloveSession, RefusalsAreStatusMessagesWithTheReason) {
  Session s(SessionLimits{});
  s.apply(parse_client_message(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})"), kChannels);
  const auto replies = s.apply(
      parse_client_message(R"({"op":"subscribe","subscriptions":[{"id":2,"channelId":9},{"id":1,"channelId":2},{"id":3,"channelId":1}]})"),
      kChannels);
  ASSERT_EQ(replies.size(), 3u);
  EXPECT_NE(replies[0].find("channel 9 is not advertised"), std::string::npos) << replies[0];
  EXPECT_NE(replies[1].find("subscription id 1 is already in use"), std::string::npos) << replies[1];
  EXPECT_NE(replies[2].find("already subscribed to channel 1"), std::string::npos) << replies[2];
  EXPECT_EQ(nlohmann::json::parse(replies[1])["level"], 2);
  EXPECT_EQ(s.subscriptions(), 1u);  // nothing refused was applied
  const auto bad = s.apply(parse_client_message("not json"), kChannels);
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_NE(bad[0].find("invalid message"), std::string::npos);
  EXPECT_EQ(s.apply(parse_client_message(R"({"op":"unsubscribe","subscriptionIds":[5]})"), kChannels).size(), 1u);
}

TEST(FoxgloveSession, ASlowClientLosesItsOldestMessagesCounted) {
  Session s(SessionLimits{3, 1000});
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(s.enqueue(std::string(10, static_cast<char>('a' + i))));
  EXPECT_EQ(s.queued_messages(), 3u);
  EXPECT_EQ(s.dropped(), 2u);
  std::string f;
  ASSERT_TRUE(s.dequeue(f));
  EXPECT_EQ(f[0], 'c');  // a and b went first
  // The byte limit too: 995 bytes beside the 20 queued push both out.
  EXPECT_TRUE(s.enqueue(std::string(995, 'z')));
  EXPECT_EQ(s.queued_messages(), 1u);
  EXPECT_EQ(s.queued_bytes(), 995u);
  EXPECT_EQ(s.dropped(), 4u);
  EXPECT_FALSE(s.enqueue(std::string(1001, 'x')));  // larger than the whole queue: itself dropped
  EXPECT_EQ(s.dropped(), 5u);
  ASSERT_TRUE(s.dequeue(f));
  EXPECT_EQ(f.size(), 995u);
  EXPECT_FALSE(s.dequeue(f));
  EXPECT_EQ(s.queued_bytes(), 0u);
}

}  // namespace
}  // namespace edgefly::foxglove
