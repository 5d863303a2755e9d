// IDL -> ROS 2 .msg: the one source of the `ros2msg` schemas that MCAP recordings and the Foxglove
// bridge carry is idl/ itself. The build runs edgefly-idl2msg over every idl/**/*.idl (the same files
// fastddsgen compiles) and embeds the result (ros2_schema.hpp), so a field renamed in an IDL file
// renames it in the schemas too.
//
// The parser reads the subset of IDL 4 edgefly's message files use: nested `module`s, one or more
// `struct`s, members of primitive, `string`, `sequence<T>` / `sequence<T, N>`, scoped struct types
// and fixed arrays `T name[N]`, integer constants in a `module <Name>_Constants` (rosidl's spelling;
// .msg lines `T NAME=N` at the top of Name), `//` comments (kept as `#` comments in the .msg),
// preprocessor lines (skipped). Anything else is an error naming file:line and the token.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace edgefly::ros2 {

/// One IDL struct as a ROS 2 message definition.
struct MsgDefinition {
  std::string ros_type;               // "nav_msgs/msg/Odometry"
  std::string text;                   // its own .msg text (no nested definitions), '\n'-terminated lines
  std::vector<std::string> depends;   // ros_type of each struct-typed field, in field order, unique
};

/// Parses one IDL file. Throws std::runtime_error("file:line: what (found 'token')") on anything
/// outside the subset above.
std::vector<MsgDefinition> parse_idl(const std::string& idl_text, const std::string& file_name);

/// The complete `ros2msg` definition of `ros_type`, as rosbag2 stores it: the type's own text first,
/// then every type it depends on (transitively, depth-first, each once), each preceded by a line of
/// 80 '=' and a line "MSG: pkg/Name" (the name as the fields spell it, as rosbag2_storage_mcap
/// writes it and Foxglove's parser resolves it). Throws if a dependency is not in `all`.
std::string complete_definition(const std::string& ros_type, const std::map<std::string, MsgDefinition>& all);

}  // namespace edgefly::ros2
