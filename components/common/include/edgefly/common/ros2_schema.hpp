// ROS 2 names and message schemas of edgefly's topics, as ROS 2 tools (rosbag2, Foxglove) expect
// them: type names "pkg/msg/Name", topic names "/uav1/odometry", and the complete `ros2msg`
// definition of each type, generated from idl/ at build time (idl_msg.hpp; one source of truth).
// Used by the recorder's MCAP file and the Foxglove bridge alike.
#pragma once

#include <cstddef>
#include <string>

namespace edgefly::ros2 {

struct Schema {
  const char* ros_type;    // "nav_msgs/msg/Odometry"
  const char* definition;  // the type's .msg text, then its nested definitions (rosbag2's ros2msg form)
};

/// The generated schema of a ROS 2 type name, or nullptr if no IDL file defines it.
const Schema* find_schema(const std::string& ros_type);
/// Every generated schema (sorted by type name) and their number.
const Schema* schemas_begin();
std::size_t schema_count();

/// DDS type name -> ROS 2 type name: "nav_msgs::msg::dds_::Odometry_" (ROS 2's mangling, fastddsgen
/// -typeros2) -> "nav_msgs/msg/Odometry"; "edgefly::msg::MpcCommand" -> "edgefly/msg/MpcCommand".
/// Throws std::invalid_argument for a name that is not pkg::msg[::dds_]::Name[_].
std::string ros_type_name(const std::string& dds_type_name);

/// DDS topic -> ROS 2 topic: "rt/uav1/odometry" -> "/uav1/odometry". Throws std::invalid_argument
/// for a topic without ROS 2's "rt/" prefix (ROS 2 would not show it as a topic).
std::string ros_topic_name(const std::string& dds_topic);

}  // namespace edgefly::ros2
