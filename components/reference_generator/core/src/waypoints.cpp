// Waypoint file readers (YAML via yaml-cpp, CSV by hand) and segment timing from a speed limit.
#include "edgefly/reference_generator/waypoints.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace edgefly::reference {
namespace {

[[noreturn]] void fail(const std::string& origin, const std::string& what) {
  throw std::invalid_argument("waypoints.file=" + origin + ": " + what);
}

// Builds a list from rows of 3 (x,y,z) or 5 (t,x,y,z,yaw) numbers; checks sizes, finiteness, time order.
WaypointList from_rows(const std::vector<std::vector<double>>& rows, const std::vector<int>& row_numbers,
                       const std::string& origin) {
  if (rows.size() < 2) fail(origin, "needs at least 2 waypoints, found " + std::to_string(rows.size()));
  WaypointList list;
  const std::size_t width = rows.front().size();
  if (width != 3 && width != 5)
    fail(origin, "row " + std::to_string(row_numbers.front()) + " has " + std::to_string(width) +
                     " values (expected x,y,z or t,x,y,z,yaw)");
  list.timed = width == 5;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    const std::string where = "row " + std::to_string(row_numbers[i]);
    if (r.size() != width)
      fail(origin, where + " has " + std::to_string(r.size()) + " values, the first row has " + std::to_string(width));
    for (double v : r)
      if (!std::isfinite(v)) fail(origin, where + " has a non-finite value");
    Waypoint w;
    if (list.timed) {
      w.t_s = r[0];
      w.p_W = {r[1], r[2], r[3]};
      w.yaw_rad = r[4];
      if (i > 0 && !(w.t_s > list.points.back().t_s))
        fail(origin, where + ": t=" + std::to_string(w.t_s) + " is not after the previous row's t (times must increase)");
    } else {
      w.p_W = {r[0], r[1], r[2]};
    }
    list.points.push_back(w);
  }
  return list;
}

}  // namespace

WaypointList parse_waypoints_csv(const std::string& text, const std::string& origin) {
  std::vector<std::vector<double>> rows;
  std::vector<int> numbers;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::vector<double> row;
    std::stringstream cells(line);
    std::string cell;
    bool numeric = true;
    while (std::getline(cells, cell, ',')) {
      std::size_t used = 0;
      const auto first = cell.find_first_not_of(" \t\r");
      const auto last = cell.find_last_not_of(" \t\r");
      const std::string trimmed = first == std::string::npos ? "" : cell.substr(first, last - first + 1);
      try {
        row.push_back(std::stod(trimmed, &used));
      } catch (const std::exception&) {
        numeric = false;
        break;
      }
      if (used != trimmed.size()) {
        numeric = false;
        break;
      }
    }
    if (!numeric) {
      // One header line ("t,x,y,z,yaw") before the first data row is allowed.
      if (!header_seen && rows.empty()) {
        header_seen = true;
        continue;
      }
      fail(origin, "line " + std::to_string(line_no) + " is not a row of numbers: '" + line + "'");
    }
    rows.push_back(std::move(row));
    numbers.push_back(line_no);
  }
  return from_rows(rows, numbers, origin);
}

WaypointList parse_waypoints_yaml(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(origin, std::string("YAML error: ") + e.what());
  }
  const YAML::Node list = root.IsMap() && root["waypoints"] ? root["waypoints"] : root;
  if (!list.IsSequence()) fail(origin, "expected a list of waypoints (at the root or under 'waypoints:')");
  std::vector<std::vector<double>> rows;
  std::vector<int> numbers;
  int index = 0;
  for (const auto& item : list) {
    std::vector<double> row;
    try {
      if (item.IsSequence()) {
        for (const auto& v : item) row.push_back(v.as<double>());
      } else if (item.IsMap()) {
        const bool timed = static_cast<bool>(item["t"]);
        if (timed) row.push_back(item["t"].as<double>());
        for (const char* k : {"x", "y", "z"}) {
          if (!item[k]) fail(origin, "waypoint " + std::to_string(index) + " lacks '" + k + "'");
          row.push_back(item[k].as<double>());
        }
        if (timed) row.push_back(item["yaw"] ? item["yaw"].as<double>() : 0.0);
      } else {
        fail(origin, "waypoint " + std::to_string(index) + " is neither a list nor a map");
      }
    } catch (const YAML::Exception& e) {
      fail(origin, "waypoint " + std::to_string(index) + ": " + e.what());
    }
    rows.push_back(std::move(row));
    numbers.push_back(index++);
  }
  return from_rows(rows, numbers, origin);
}

WaypointList load_waypoints(const std::string& path) {
  std::ifstream f(path);
  if (!f) fail(path, "cannot open the file (give an existing .yaml, .yml or .csv path)");
  std::stringstream ss;
  ss << f.rdbuf();
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == "csv") return parse_waypoints_csv(ss.str(), path);
  if (ext == "yaml" || ext == "yml") return parse_waypoints_yaml(ss.str(), path);
  fail(path, "unknown extension '" + ext + "' (use .yaml, .yml or .csv)");
}

std::vector<double> waypoint_times(const WaypointList& list, double max_speed_mps, double max_accel_mps2,
                                   double min_segment_s) {
  std::vector<double> t{0.0};
  if (list.timed) {
    for (const auto& w : list.points) {
      if (&w != &list.points.front()) t.push_back(w.t_s - list.points.front().t_s);
    }
    return t;
  }
  // Rest-to-rest min-jerk peaks: speed 1.875 d/T, acceleration 5.7735 d/T^2. The optimised spline
  // passes waypoints without stopping and usually peaks lower; validate() samples the result anyway.
  for (std::size_t i = 1; i < list.points.size(); ++i) {
    const double d = (list.points[i].p_W - list.points[i - 1].p_W).norm();
    const double T = std::max({1.875 * d / max_speed_mps, std::sqrt(5.7735 * d / max_accel_mps2), min_segment_s});
    t.push_back(t.back() + T);
  }
  return t;
}

}  // namespace edgefly::reference
