// The topics of one vehicle as tools outside the loop see them: the recorder (CSV + flight.mcap)
// and the Foxglove bridge read them raw, by this one table, so a recorded flight and the live view
// carry the same channels, types and schemas.
#pragma once

#include "edgefly/common/dds.hpp"
#include "edgefly/common/ros2_schema.hpp"

#include <string>
#include <vector>

namespace edgefly::topics {

struct VehicleTopic {
  std::string name;            // below rt/<namespace>/, e.g. "odometry"
  dds::RawTypeInfo type;       // DDS type name and max size, from the generated PubSubType
  std::string ros_type;        // ROS 2 type name, e.g. "nav_msgs/msg/Odometry"
  const ros2::Schema* schema;  // its ros2msg definition, generated from idl/ (never null)
  dds::Qos offered;            // the QoS its edgefly publisher offers (default configs; rosbag2
                               // replays a topic with the QoS its recording says was offered)
};

/// Every topic of a vehicle, in a fixed order. Throws std::logic_error at first use if a type has no
/// generated schema (an IDL file missing from the build).
const std::vector<VehicleTopic>& vehicle_topics();
/// The entry named `name`; throws std::out_of_range naming it and the known names.
const VehicleTopic& vehicle_topic(const std::string& name);

}  // namespace edgefly::topics
