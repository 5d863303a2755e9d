// Waypoint lists for the "waypoints" trajectory, read from YAML or CSV. Rows are either
// t,x,y,z,yaw (timed) or x,y,z (times derived from a maximum speed).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace edgefly::reference {

struct Waypoint {
  double t_s = 0.0;                             // only meaningful when the list is timed
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // [m]
  double yaw_rad = 0.0;                         // only meaningful when the list is timed
};

struct WaypointList {
  bool timed = false;                           // rows had t and yaw
  std::vector<Waypoint> points;
};

/// Reads a .yaml/.yml (a list of [t,x,y,z,yaw] / [x,y,z] rows or {t,x,y,z,yaw} maps, at the root or
/// under "waypoints:") or a .csv (3 or 5 numbers a row; '#' comments and one header line allowed).
/// Throws std::invalid_argument naming the file, the row and the problem.
WaypointList load_waypoints(const std::string& path);
WaypointList parse_waypoints_csv(const std::string& text, const std::string& origin = "<csv>");
WaypointList parse_waypoints_yaml(const std::string& text, const std::string& origin = "<yaml>");

/// Segment times of an untimed list: each segment long enough that a rest-to-rest min-jerk move
/// would keep within max_speed (peak 1.875 d/T) and max_accel (peak 5.774 d/T^2), at least min_segment_s.
std::vector<double> waypoint_times(const WaypointList& list, double max_speed_mps, double max_accel_mps2,
                                   double min_segment_s);

}  // namespace edgefly::reference
