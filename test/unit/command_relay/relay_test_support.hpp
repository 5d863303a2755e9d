// Shared pieces of the relay tests: a nominal MPC command and test parameters.
#pragma once

#include "edgefly/command_relay/relay.hpp"

namespace edgefly::relay::test {

constexpr TimeNs kMs = 1'000'000;
constexpr std::uint64_t kHost = 0xED6EF1;

/// Test parameters: the defaults with shorter failsafe timers so timelines stay short.
inline Params test_params() {
  Params p;
  p.failsafe.fresh_timeout_s = 0.05;
  p.failsafe.coast_max_s = 0.3;
  p.failsafe.fallback_timeout_s = 0.5;
  p.failsafe.recover_count = 3;
  p.validation.max_age_s = 0.2;
  p.vehicle.mass_kg = 2.0;
  return p;
}

/// Command j of a 100 Hz MPC: solved from odometry stamped gen_ms, plan starting there, 100 steps of
/// 10 ms. Step k carries roll = 1e-3 k (checks the playback index) and yaw rate = 1e-3 seq (checks
/// which command is played).
inline MpcCommand nominal_command(const std::string& controller, std::uint64_t seq, TimeNs gen_ns) {
  MpcCommand c;
  c.controller_id = controller;
  c.seq = seq;
  c.edge_host_id = kHost;
  c.odom_stamp_ns = gen_ns;
  c.odom_receive_ns = gen_ns + 10 * kMs;
  c.solve_start_ns = gen_ns + 10 * kMs;
  c.solve_end_ns = gen_ns + 15 * kMs;
  c.send_ns = gen_ns + 16 * kMs;
  c.plan_start_ns = gen_ns;
  c.dt_s = 0.01;
  c.plan.resize(100);
  for (std::size_t k = 0; k < c.plan.size(); ++k) {
    c.plan[k].thrust_mps2 = kGravity_mps2;
    c.plan[k].roll_rad = 1e-3 * static_cast<double>(k);
    c.plan[k].pitch_rad = 0.0;
    c.plan[k].yaw_rate_rad_s = 1e-3 * static_cast<double>(seq % 1000);
  }
  return c;
}

inline OdometrySample odom_at(TimeNs t_ns, const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W = Eigen::Vector3d::Zero()) {
  OdometrySample o;
  o.stamp_ns = t_ns;
  o.p_W = p_W;
  o.v_W = v_W;
  return o;
}

}  // namespace edgefly::relay::test
