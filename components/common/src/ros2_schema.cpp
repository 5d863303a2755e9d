// ROS 2 names and the generated schema table (see ros2_schema.hpp).
#include "edgefly/common/ros2_schema.hpp"

#include <cstring>
#include <stdexcept>

namespace edgefly::ros2 {
namespace generated {
extern const Schema kSchemas[];  // ros2_schemas.cpp, written by edgefly-idl2msg
extern const std::size_t kSchemaCount;
}  // namespace generated

const Schema* schemas_begin() { return generated::kSchemas; }
std::size_t schema_count() { return generated::kSchemaCount; }

const Schema* find_schema(const std::string& ros_type) {
  for (std::size_t i = 0; i < generated::kSchemaCount; ++i)
    if (ros_type == generated::kSchemas[i].ros_type) return &generated::kSchemas[i];
  return nullptr;
}

std::string ros_type_name(const std::string& dds) {
  const auto bad = [&] {
    return std::invalid_argument("DDS type name '" + dds +
                                 "' is not pkg::msg::Name or ROS 2's pkg::msg::dds_::Name_");
  };
  const auto first = dds.find("::msg::");
  if (first == std::string::npos || first == 0) throw bad();
  const std::string pkg = dds.substr(0, first);
  std::string name = dds.substr(first + 7);
  if (name.rfind("dds_::", 0) == 0) {
    name = name.substr(6);
    if (name.size() < 2 || name.back() != '_') throw bad();
    name.pop_back();
  }
  if (name.empty() || name.find(':') != std::string::npos || pkg.find(':') != std::string::npos) throw bad();
  return pkg + "/msg/" + name;
}

std::string ros_topic_name(const std::string& dds_topic) {
  if (dds_topic.rfind("rt/", 0) != 0 || dds_topic.size() == 3)
    throw std::invalid_argument("DDS topic '" + dds_topic + "' has no ROS 2 name (ROS 2 topics are rt/<name> on DDS)");
  return dds_topic.substr(2);
}

}  // namespace edgefly::ros2
