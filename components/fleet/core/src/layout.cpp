// Fleet layout: namespaces, altitude separation and phase spread (see layout.hpp).
#include "edgefly/fleet/layout.hpp"

#include "edgefly/common/params.hpp"

#include <cmath>
#include <stdexcept>

namespace edgefly::fleet {

namespace {
constexpr double kTwoPi = 6.283185307179586;
}

void bind(params::Table& t, LayoutParams& p, bool sim_keys) {
  t.add("fleet.vehicles", &p.vehicles, "vehicles hosted by this process (--vehicles N)", 1, 1024);
  t.add("fleet.first_vehicle", &p.first_vehicle,
        "fleet index of the first hosted vehicle: namespaces <prefix><first> ... (shards of a larger fleet)", 1, 100000);
  t.add("fleet.namespace_prefix", &p.namespace_prefix, "vehicle k's namespace is <prefix>k, e.g. uav3");
  if (!sim_keys) return;
  t.add("fleet.fleet_size", &p.fleet_size,
        "vehicles in the whole fleet (phases are spread over it); 0 = first_vehicle - 1 + vehicles", 0, 100000);
  t.add("fleet.altitude_step_m", &p.altitude_step_m, "vehicle k flies at altitude_m + (k - 1) * this", 0.0, 100.0);
  t.add("fleet.phase_shift", &p.phase_shift,
        "rotate vehicle k's trajectory by 2 pi (k - 1) / fleet_size about the trajectory centre");
  t.rule([&p]() -> std::optional<std::string> {
    if (p.fleet_size != 0 && p.fleet_size < p.first_vehicle - 1 + p.vehicles)
      return "fleet.fleet_size: " + std::to_string(p.fleet_size) + " is smaller than the last hosted index " +
             std::to_string(p.first_vehicle - 1 + p.vehicles) + " (set 0 or at least first_vehicle - 1 + vehicles)";
    return std::nullopt;
  });
}

std::string vehicle_namespace(const std::string& prefix, int index) { return prefix + std::to_string(index); }

std::vector<VehicleSlot> layout(const LayoutParams& p) {
  if (p.vehicles < 1) throw std::invalid_argument("fleet.vehicles: " + std::to_string(p.vehicles) + " (must be >= 1)");
  if (p.first_vehicle < 1)
    throw std::invalid_argument("fleet.first_vehicle: " + std::to_string(p.first_vehicle) + " (must be >= 1)");
  const int last = p.first_vehicle - 1 + p.vehicles;
  const int size = p.fleet_size == 0 ? last : p.fleet_size;
  if (size < last)
    throw std::invalid_argument("fleet.fleet_size: " + std::to_string(size) + " < last hosted index " +
                                std::to_string(last) + " (set 0 or a larger fleet size)");
  std::vector<VehicleSlot> out;
  out.reserve(static_cast<std::size_t>(p.vehicles));
  for (int k = p.first_vehicle; k <= last; ++k) {
    VehicleSlot s;
    s.index = k;
    s.ns = vehicle_namespace(p.namespace_prefix, k);
    s.altitude_offset_m = (k - 1) * p.altitude_step_m;
    s.phase_rad = p.phase_shift ? kTwoPi * (k - 1) / size : 0.0;
    out.push_back(s);
  }
  return out;
}

Eigen::Vector3d rotate_point(const Eigen::Vector3d& p_W, const Eigen::Vector2d& c, double phase_rad) {
  const double cs = std::cos(phase_rad), sn = std::sin(phase_rad);
  const double dx = p_W.x() - c.x(), dy = p_W.y() - c.y();
  return {c.x() + cs * dx - sn * dy, c.y() + sn * dx + cs * dy, p_W.z()};
}

void rotate_sample(ReferenceSample& s, const Eigen::Vector2d& c, double phase_rad, bool rotate_yaw) {
  if (phase_rad == 0.0) return;
  const double cs = std::cos(phase_rad), sn = std::sin(phase_rad);
  const auto rot = [&](Eigen::Vector3d& v) { v = Eigen::Vector3d(cs * v.x() - sn * v.y(), sn * v.x() + cs * v.y(), v.z()); };
  s.p_W = rotate_point(s.p_W, c, phase_rad);
  rot(s.v_W);
  rot(s.a_W);
  if (rotate_yaw) s.yaw_rad = wrap_pi(s.yaw_rad + phase_rad);
}

}  // namespace edgefly::fleet
