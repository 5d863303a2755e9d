// IDL -> ROS 2 .msg: the generator's mapping of every IDL construct edgefly uses, its errors, and
// the complete (nested) definitions it embeds for the recorder and the bridge.
#include "edgefly/common/idl_msg.hpp"
#include "edgefly/common/ros2_schema.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>

namespace edgefly::ros2 {
namespace {

std::map<std::string, MsgDefinition> parse_all(const std::string& idl) {
  std::map<std::string, MsgDefinition> all;
  for (auto& d : parse_idl(idl, "test.idl")) all[d.ros_type] = d;
  return all;
}

TEST(IdlMsg, MapsTypesArraysSequencesAndComments) {
  const auto defs = parse_idl(R"(// A test message.
// Second line.
#ifndef GUARD
#include "x/msg/Y.idl"
module pkg {
  module msg {
    struct Inner { double v; };
    struct Outer {
      long a;                 // [s] seconds
      unsigned long b;
      long long c;
      unsigned long long d;
      short e;
      unsigned short f;
      octet g;
      boolean h;
      float i;
      double j[36];
      string k;
      sequence<double> l;
      sequence<pkg::msg::Inner, 400> m;  // bounded
                              // continued comment
      Inner n;
      geometry_msgs::msg::Point o;
      string<8> p;
    };
  };
};
#endif
)", "t.idl");
  ASSERT_EQ(defs.size(), 2u);
  EXPECT_EQ(defs[0].ros_type, "pkg/msg/Inner");
  EXPECT_EQ(defs[0].text, "# A test message.\n# Second line.\nfloat64 v\n");
  EXPECT_EQ(defs[1].ros_type, "pkg/msg/Outer");
  EXPECT_EQ(defs[1].text,
            "int32 a  # [s] seconds\n"
            "uint32 b\nint64 c\nuint64 d\nint16 e\nuint16 f\nuint8 g\nbool h\nfloat32 i\n"
            "float64[36] j\nstring k\nfloat64[] l\n"
            "pkg/Inner[<=400] m  # bounded\n"
            "# continued comment\n"
            "pkg/Inner n\ngeometry_msgs/Point o\nstring<=8 p\n");
  EXPECT_EQ(defs[1].depends, (std::vector<std::string>{"pkg/msg/Inner", "geometry_msgs/msg/Point"}));
}

TEST(IdlMsg, RejectsWhatRos2CannotSay) {
  const auto fails = [](const std::string& body, const std::string& needle) {
    try {
      parse_idl("module p { module msg { struct S { " + body + " }; }; };", "bad.idl");
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.idl:1:"), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "accepted: " << body;
  };
  fails("double Bad;", "not a ROS 2 field name");
  fails("double a__b;", "not a ROS 2 field name");
  fails("double a; double a;", "declared twice");
  fails("sequence<sequence<double>> s;", "sequence of sequences");
  fails("double m[2][2];", "multi-dimensional");
  fails("long double x;", "long double");
  fails("union u;", "outside edgefly's IDL subset");
  fails("other::Type t;", "not in a ROS 2 package module");
  fails("double a", "expected ';'");
  EXPECT_THROW(parse_idl("module p { module msg { struct S { }; }; };", "e.idl"), std::runtime_error);
  EXPECT_THROW(parse_idl("module p { struct S { double a; }; };", "e.idl"), std::runtime_error);  // not pkg::msg
  EXPECT_THROW(parse_idl("module p { module msg {", "e.idl"), std::runtime_error);
}

// rosidl spells a message's constants as module <Name>_Constants beside struct Name: they become the
// .msg constant lines "T NAME=N" at the top of Name (trailing comments kept), and nothing else.
TEST(IdlMsg, ConstantsModuleBecomesConstantLines) {
  const auto defs = parse_idl(R"(
module p { module msg {
  module S_Constants {
    const octet STATE_A = 0;  // first
    const octet STATE_B = 1;
    const long OFFSET = -3;
  };
  struct S { octet state; };
}; };)", "c.idl");
  ASSERT_EQ(defs.size(), 1u);
  EXPECT_EQ(defs[0].ros_type, "p/msg/S");
  EXPECT_EQ(defs[0].text, "uint8 STATE_A=0  # first\nuint8 STATE_B=1\nint32 OFFSET=-3\nuint8 state\n");
  EXPECT_THROW(parse_idl("module p { module msg { module S_Constants { octet A = 0; }; }; };", "e.idl"),
               std::runtime_error);  // no 'const'
  EXPECT_THROW(parse_idl("module p { module msg { module S_Constants { const octet A = x; }; }; };", "e.idl"),
               std::runtime_error);  // not an integer
  // The shipped IDL: the relay states and command statuses are in the schemas Foxglove reads.
  const Schema* status = find_schema("edgefly/msg/RelayStatus");
  ASSERT_NE(status, nullptr);
  EXPECT_NE(std::string(status->definition).find("uint8 STATE_FALLBACK=3"), std::string::npos);
  const Schema* cmd = find_schema("edgefly/msg/MpcCommand");
  ASSERT_NE(cmd, nullptr);
  EXPECT_NE(std::string(cmd->definition).find("uint8 STATUS_SAFE_PLAN=2"), std::string::npos);
}

TEST(IdlMsg, CompleteDefinitionAppendsEachDependencyOnceDepthFirst) {
  const auto all = parse_all(R"(
module a { module msg {
  struct Leaf { double x; };
  struct Mid { a::msg::Leaf l; };
  struct Top { a::msg::Mid m; a::msg::Leaf l2; sequence<a::msg::Mid> ms; };
}; };)");
  const std::string sep(80, '=');
  EXPECT_EQ(complete_definition("a/msg/Top", all),
            "a/Mid m\na/Leaf l2\na/Mid[] ms\n" + sep + "\nMSG: a/Mid\na/Leaf l\n" + sep +
                "\nMSG: a/Leaf\nfloat64 x\n");
  EXPECT_THROW(complete_definition("a/msg/None", all), std::runtime_error);
  auto missing = all;
  missing.erase("a/msg/Leaf");
  EXPECT_THROW(complete_definition("a/msg/Top", missing), std::runtime_error);
}

// The table built from idl/ holds every message with its nested definitions in rosbag2's form.
TEST(Ros2Schema, GeneratedFromTheIdlTree) {
  const Schema* odom = find_schema("nav_msgs/msg/Odometry");
  ASSERT_NE(odom, nullptr);
  const std::string text = odom->definition;
  EXPECT_EQ(text.rfind("# ROS 2 nav_msgs/msg/Odometry.", 0), 0u) << text.substr(0, 80);
  for (const char* line : {"\nstd_msgs/Header header\n", "\nstring child_frame_id  #", "\nfloat64[36] covariance",
                           "\nMSG: std_msgs/Header\n", "\nMSG: builtin_interfaces/Time\n",
                           "\nMSG: geometry_msgs/PoseWithCovariance\n", "\nMSG: geometry_msgs/Quaternion\n",
                           "\nint32 sec", "\nuint32 nanosec"})
    EXPECT_NE(text.find(line), std::string::npos) << line;
  EXPECT_EQ(text.find("MSG: nav_msgs/Odometry"), std::string::npos);  // the top type is not repeated
  std::size_t count = 0;
  for (std::size_t at = 0; (at = text.find("MSG: geometry_msgs/Vector3\n", at)) != std::string::npos; ++at) ++count;
  EXPECT_EQ(count, 1u) << "each nested type once";
  const Schema* cmd = find_schema("edgefly/msg/MpcCommand");
  ASSERT_NE(cmd, nullptr);
  EXPECT_NE(std::string(cmd->definition).find("\nedgefly/PlanInput[<=400] plan"), std::string::npos);
  EXPECT_NE(std::string(cmd->definition).find("\nMSG: edgefly/PlanInput\n"), std::string::npos);
  EXPECT_EQ(find_schema("nav_msgs/msg/Path"), nullptr);
  EXPECT_GE(schema_count(), 20u);
}

TEST(Ros2Schema, Names) {
  EXPECT_EQ(ros_type_name("nav_msgs::msg::dds_::Odometry_"), "nav_msgs/msg/Odometry");
  EXPECT_EQ(ros_type_name("edgefly::msg::MpcCommand"), "edgefly/msg/MpcCommand");
  EXPECT_THROW(ros_type_name("Odometry"), std::invalid_argument);
  EXPECT_THROW(ros_type_name("nav_msgs::msg::dds_::Odometry"), std::invalid_argument);
  EXPECT_THROW(ros_type_name("a::b::msg::C"), std::invalid_argument);
  EXPECT_EQ(ros_topic_name("rt/uav1/odometry"), "/uav1/odometry");
  EXPECT_EQ(ros_topic_name("rt/uav1/relay/loop_timing"), "/uav1/relay/loop_timing");
  EXPECT_THROW(ros_topic_name("uav1/odometry"), std::invalid_argument);
  EXPECT_THROW(ros_topic_name("rt/"), std::invalid_argument);
}

}  // namespace
}  // namespace edgefly::ros2
