// One vehicle of the fleet simulator (see vehicle_sim.hpp).
#include "vehicle_sim.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"
#include "edgefly/common/host_id.hpp"

#include <algorithm>
#include <cmath>

namespace edgefly::fleet {

VehicleSim::VehicleSim(const VehicleSlot& where, const reference::Params& trajectory,
                       const vehicle::VehicleParams& vehicle, const vehicle::SimParams& sim,
                       const VehicleSimSettings& settings)
    : rtt(settings.capacity),
      exec(settings.capacity),
      ttre(settings.capacity),
      tter(settings.capacity),
      solve(settings.capacity),
      err(settings.capacity),
      err_after(settings.capacity),
      where_(where),
      settings_(settings),
      trajectory_params_(trajectory),
      trajectory_(reference::Trajectory::from_params(trajectory)),
      vehicle_(vehicle, sim),
      relay_(settings.relay, host_id()),
      deadline_(static_cast<TimeNs>(std::llround(settings.period_s * 1e9))),
      centre_xy_(trajectory.centre_xy_m.at(0), trajectory.centre_xy_m.at(1)),
      rotate_yaw_(trajectory.yaw.mode == "tangent"),
      period_ns_(static_cast<TimeNs>(std::llround(settings.period_s * 1e9))),
      child_frame_id_(where.ns + "/base_link") {
  track.reserve(settings.tracking_csv ? settings.capacity : 0);
  state_sequence.reserve(64);
  preview_.samples.reserve(static_cast<std::size_t>(settings.preview_count));
}

bool VehicleSim::in_window(TimeNs now_ns) const {
  return first_command_ns_ && ns_to_s(now_ns - *first_command_ns_) >= settings_.stats_warmup_s;
}

ReferenceSample VehicleSim::reference_at(TimeNs t_ns, TimeNs t0_ns) const {
  ReferenceSample s = trajectory_.sample(ns_to_s(t_ns - t0_ns));
  rotate_sample(s, centre_xy_, where_.phase_rad, rotate_yaw_);
  return s;
}

const relay::CommandResult& VehicleSim::on_command(const edgefly::msg::MpcCommand& m, TimeNs now_ns) {
  const relay::CommandResult& r = relay_.on_command(m, now_ns);
  if (!r.verdict.accepted()) return r;
  const MpcCommand& cmd = relay_.command();
  if (!first_command_ns_) first_command_ns_ = now_ns;
  const bool window = in_window(now_ns);
  if (window && last_accepted_ns_) gap.add(ns_to_s(now_ns - *last_accepted_ns_) * 1e3);
  last_accepted_ns_ = now_ns;
  controllers.insert(cmd.controller_id);  // a known id: found, no allocation
  if (!r.timed) return r;
  const auto& t = r.timing;
  deadline_.on_command(cmd.odom_stamp_ns, now_ns);
  if (window) {
    ++timed;
    if (recorder::chain_complete(t.t_ttre_ms, t.t_exec_ms, t.t_tter_ms, t.rtt_ms)) ++complete;
    rtt.add(t.rtt_ms);
    exec.add(t.t_exec_ms);
    ttre.add(t.t_ttre_ms);
    tter.add(t.t_tter_ms);
    solve.add(t.solve_ms);
  }
  return r;
}

VehicleSim::Tick VehicleSim::tick(TimeNs now_ns, bool with_reference, bool with_status) {
  Tick out;
  // 1. relay: the buffered plan at now (or the failsafe) -> the vehicle's flight controller
  const AttitudeThrustCommand& cmd = relay_.tick(now_ns);
  const relay::RelayState state = relay_.relay().state();
  if (state != last_state_) {
    out = {true, last_state_, state};
    last_state_ = state;
    state_sequence.emplace_back(relay::to_string(state));
  }
  if (!t0_ns_ && state == relay::RelayState::kNominal) t0_ns_ = now_ns + s_to_ns(settings_.start_delay_s);
  if (!vehicle_.apply(cmd)) ++cmd_rejected_by_vehicle;
  // 2. physics over one period (1/sim.rate_hz RK4 substeps)
  vehicle_.advance(settings_.period_s);
  const OdometrySample odom = vehicle_.odometry(settings_.clock_ns ? settings_.clock_ns() : now_wall_ns());
  relay_.relay().on_odometry(odom, odom.stamp_ns);
  deadline_.on_cycle(odom.stamp_ns, in_window(odom.stamp_ns));
  convert::to_msg(odom, frame_id_, child_frame_id_, odom_msg_);
  // 3. reference: held at the start until the trajectory clock runs
  const TimeNs t0 = t0_ns_ ? *t0_ns_ : now_ns + s_to_ns(settings_.start_delay_s);
  if (with_reference) {
    const TimeNs dt_ns = s_to_ns(settings_.preview_dt_s);
    const TimeNs since = std::max<TimeNs>(0, now_ns - t0);
    const TimeNs stamp = t0 + (since / dt_ns) * dt_ns;  // on the trajectory's grid, as the generator does
    reference::fill_preview(trajectory_, t0, stamp, settings_.preview_dt_s, settings_.preview_count, preview_);
    for (auto& rs : preview_.samples) rotate_sample(rs, centre_xy_, where_.phase_rad, rotate_yaw_);
    relay_.relay().on_reference_point(preview_.samples.front().p_W, preview_.samples.front().yaw_rad);
    convert::to_msg(preview_, frame_id_, ref_msg_);
    if (settings_.setpoint) convert::to_msg(preview_.samples.front(), frame_id_, setpoint_msg_);
  }
  // 4. tracking error against this vehicle's reference at the odometry stamp
  if (t0_ns_) {
    const ReferenceSample r = reference_at(odom.stamp_ns, t0);
    const double e = (r.p_W - odom.p_W).norm();
    err.add(e);
    if (ns_to_s(odom.stamp_ns - t0) >= trajectory_.ramp_duration_s() + settings_.settle_s) err_after.add(e);
    if (settings_.tracking_csv && track.size() < track.capacity()) track.push_back({ns_to_s(odom.stamp_ns - t0), odom.p_W, r.p_W});
  }
  // 5. the relay's status
  if (with_status) relay_.status(now_ns);
  return out;
}

void VehicleSim::finish(TimeNs end_ns) {
  deadline_.finish(end_ns);
  if (first_command_ns_) window_s = std::max(0.0, ns_to_s(end_ns - *first_command_ns_) - settings_.stats_warmup_s);
}

}  // namespace edgefly::fleet
