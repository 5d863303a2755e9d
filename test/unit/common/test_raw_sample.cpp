// Raw samples: the bytes a RawReader keeps are the typed writer's serialization (encapsulation
// header included), decode with the generated type to the values sent, and survive the RawType's
// round trip through Fast DDS's payload interface. The vehicle topic table names a schema for each.
#include "edgefly/common/dds.hpp"
#include "edgefly/common/vehicle_topics.hpp"

#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <edgefly/msg/RelayStatusPubSubTypes.h>

#include <gtest/gtest.h>

#include <cstring>

namespace edgefly::dds {
namespace {

using OdomDecoder = Decoder<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>;

nav_msgs::msg::Odometry sample_odometry() {
  nav_msgs::msg::Odometry m;
  m.header().stamp().sec(1700000000);
  m.header().stamp().nanosec(123456789);
  m.header().frame_id("world");
  m.child_frame_id("uav1/base_link");
  m.pose().pose().position().x(1.25);
  m.pose().pose().position().y(-2.5);
  m.pose().pose().position().z(3.0);
  m.pose().pose().orientation().w(1.0);
  m.pose().covariance()[35] = 0.5;
  m.twist().twist().linear().z(-0.75);
  return m;
}

TEST(RawSample, BytesAreTheWriterSerializationAndDecodeBack) {
  const auto info = RawTypeInfo::of<nav_msgs::msg::OdometryPubSubType>();
  EXPECT_EQ(info.name, "nav_msgs::msg::dds_::Odometry_");
  OdomDecoder dec(info);
  SerializedSample s;
  ASSERT_TRUE(dec.encode(sample_odometry(), s));
  ASSERT_GT(s.size(), 4u);
  EXPECT_LE(s.size(), info.max_size);
  // CDR little-endian encapsulation (0x00 0x01), options 0: what ROS 2 and rosbag2 carry.
  EXPECT_EQ(s.data()[0], 0x00);
  EXPECT_EQ(s.data()[1], 0x01);
  EXPECT_EQ(s.data()[2], 0x00);
  EXPECT_EQ(s.data()[3], 0x00);
  const auto* m = dec.decode(s);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->header().stamp().sec(), 1700000000);
  EXPECT_EQ(m->header().stamp().nanosec(), 123456789u);
  EXPECT_EQ(m->child_frame_id(), "uav1/base_link");
  EXPECT_EQ(m->pose().pose().position().y(), -2.5);
  EXPECT_EQ(m->pose().covariance()[35], 0.5);
  EXPECT_EQ(m->twist().twist().linear().z(), -0.75);
}

TEST(RawSample, RawTypeKeepsAndReturnsTheExactBytes) {
  const auto info = RawTypeInfo::of<nav_msgs::msg::OdometryPubSubType>();
  OdomDecoder dec(info);
  SerializedSample sent;
  ASSERT_TRUE(dec.encode(sample_odometry(), sent));
  // As Fast DDS calls it: the received payload (from its pool) -> the reader's sample.
  eprosima::fastrtps::rtps::SerializedPayload_t wire(info.max_size);
  std::memcpy(wire.data, sent.data(), sent.size());
  wire.length = static_cast<std::uint32_t>(sent.size());
  RawType type(info);
  EXPECT_EQ(std::string(type.getName()), info.name);
  EXPECT_EQ(type.m_typeSize, info.max_size);
  void* kept = type.createData();
  ASSERT_TRUE(type.deserialize(&wire, kept));
  auto& k = *static_cast<SerializedSample*>(kept);
  ASSERT_EQ(k.size(), sent.size());
  EXPECT_EQ(std::memcmp(k.data(), sent.data(), sent.size()), 0);
  EXPECT_EQ(type.getSerializedSizeProvider(kept)(), sent.size());
  // A larger sample grows the kept buffer (a string longer than the last one).
  auto big = sample_odometry();
  big.child_frame_id(std::string(600, 'x'));
  SerializedSample big_bytes;
  ASSERT_TRUE(dec.encode(big, big_bytes));
  eprosima::fastrtps::rtps::SerializedPayload_t wire2(static_cast<std::uint32_t>(big_bytes.size()));
  std::memcpy(wire2.data, big_bytes.data(), big_bytes.size());
  wire2.length = static_cast<std::uint32_t>(big_bytes.size());
  ASSERT_TRUE(type.deserialize(&wire2, kept));
  ASSERT_NE(dec.decode(k), nullptr);
  EXPECT_EQ(dec.decode(k)->child_frame_id().size(), 600u);
  // ... and a raw writer sends what it holds.
  eprosima::fastrtps::rtps::SerializedPayload_t out(4096);
  ASSERT_TRUE(type.serialize(kept, &out));
  EXPECT_EQ(out.length, big_bytes.size());
  EXPECT_EQ(std::memcmp(out.data, big_bytes.data(), big_bytes.size()), 0);
  type.deleteData(kept);
}

TEST(RawSample, GarbageDoesNotDecode) {
  OdomDecoder dec(RawTypeInfo::of<nav_msgs::msg::OdometryPubSubType>());
  SerializedSample good;
  ASSERT_TRUE(dec.encode(sample_odometry(), good));
  ASSERT_NE(dec.decode(good), nullptr);  // positive control
  SerializedSample cut;
  cut.assign(good.data(), 40);  // inside the covariance
  EXPECT_EQ(dec.decode(cut), nullptr);
}

TEST(RawSample, ADecoderOfAnotherTypeIsRefused) {
  EXPECT_THROW(OdomDecoder(RawTypeInfo::of<edgefly::msg::RelayStatusPubSubType>()), std::logic_error);
}

TEST(VehicleTopics, EveryTopicHasItsRos2NameAndSchema) {
  const auto& all = topics::vehicle_topics();
  ASSERT_EQ(all.size(), 9u);
  for (const auto& t : all) {
    ASSERT_NE(t.schema, nullptr) << t.name;
    EXPECT_EQ(t.ros_type, t.schema->ros_type);
    EXPECT_GT(t.type.max_size, 4u) << t.name;
  }
  EXPECT_EQ(topics::vehicle_topic("odometry").ros_type, "nav_msgs/msg/Odometry");
  EXPECT_EQ(topics::vehicle_topic("ground_truth/odometry").ros_type, "nav_msgs/msg/Odometry");
  EXPECT_EQ(topics::vehicle_topic("relay/status").ros_type, "edgefly/msg/RelayStatus");
  EXPECT_EQ(topics::vehicle_topic("relay/status").type.name, "edgefly::msg::RelayStatus");
  EXPECT_EQ(topics::vehicle_topic("command/roll_pitch_yawrate_thrust").ros_type, "mav_msgs/msg/RollPitchYawrateThrust");
  EXPECT_THROW(topics::vehicle_topic("nope"), std::out_of_range);
}

}  // namespace
}  // namespace edgefly::dds
