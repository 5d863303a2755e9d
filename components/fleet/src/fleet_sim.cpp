// The multi-vehicle robot side (see fleet_sim.hpp).
#include "fleet_sim.hpp"

#include "edgefly/command_relay/convert.hpp"
#include "edgefly/command_relay/relay.hpp"
#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"
#include "edgefly/fleet/deadline_monitor.hpp"
#include "edgefly/recorder/stats.hpp"
#include "edgefly/recorder/summary.hpp"
#include "edgefly/recorder/summary_json.hpp"
#include "edgefly/reference_generator/trajectory.hpp"

#include <edgefly/msg/LoopTimingPubSubTypes.h>
#include <edgefly/msg/MpcCommandPubSubTypes.h>
#include <edgefly/msg/RelayStatusPubSubTypes.h>
#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>
#include <mav_msgs/msg/RollPitchYawrateThrustPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectoryPubSubTypes.h>

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

namespace edgefly::fleet {

void FleetSimConfig::bind(params::Table& t) {
  fleet::bind(t, fleet, true);
  fleet::bind(t, sched);
  t.add("urdf", &urdf, "vehicle description (URDF with <edgefly_multirotor>); relative to the config file");
  t.add("odometry_rate_hz", &odometry_rate_hz,
        "odometry rate of every vehicle; also the relay rate and the real-time pacing of the simulation", 1.0, 1000.0);
  vehicle::bind(t, urdf_options);
  vehicle::bind(t, sim);
  relay::bind(t, relay);
  t.add("status_rate_hz", &status_rate_hz, "relay/status publish rate per vehicle", 0.5, 200.0);
  reference::bind(t, trajectory);
  t.add("reference_rate_hz", &reference_rate_hz, "reference preview publish rate per vehicle", 1.0, 1000.0);
  t.add("start_delay_s", &start_delay_s,
        "each vehicle's trajectory clock starts this long after its relay first reaches NOMINAL (until then: hold the start)",
        0.0, 60.0);
  t.add("stagger", &stagger, "spread the vehicles' simulation ticks evenly over one odometry period");
  t.add("publish_attitude", &publish_attitude, "also publish rt/<ns>/command/roll_pitch_yawrate_thrust (the relay output)");
  t.add("publish_setpoint", &publish_setpoint, "also publish rt/<ns>/setpoint (current reference pose)");
  t.add("output_dir", &output_dir, "run folder: <ns>/summary.json, <ns>/tracking.csv, fleet_sim.json (empty = none)");
  t.add("settle_s", &settle_s, "'after ramp' tracking statistics start this long after the ramp-in ends", 0.0, 3600.0);
  t.add("stats.warmup_s", &stats_warmup_s, "timing and deadline statistics start this long after a vehicle's first command",
        0.0, 3600.0);
  t.add("tracking_csv", &tracking_csv, "write <output_dir>/<ns>/tracking.csv");
  t.rule([this]() -> std::optional<std::string> {
    if (sim.rate_hz < odometry_rate_hz)
      return "sim.rate_hz: " + std::to_string(sim.rate_hz) + " is below odometry_rate_hz " + std::to_string(odometry_rate_hz) +
             " (the integrator must step at least once per odometry sample)";
    if (reference_rate_hz > odometry_rate_hz)
      return "reference_rate_hz: " + std::to_string(reference_rate_hz) + " above odometry_rate_hz " +
             std::to_string(odometry_rate_hz) + " (references are published from the vehicle tick)";
    return std::nullopt;
  });
}

namespace {


struct Series {
  std::vector<double> v;
  explicit Series(std::size_t cap) { v.reserve(cap); }
  void add(double x) {
    if (v.size() < v.capacity()) v.push_back(x);
  }
};

nlohmann::json stats_json(const std::vector<double>& v) { return recorder::stats_json(recorder::summarize(v)); }

using OdomWriter = dds::Writer<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>;
using RefWriter = dds::Writer<trajectory_msgs::msg::MultiDOFJointTrajectory,
                              trajectory_msgs::msg::MultiDOFJointTrajectoryPubSubType>;
using StatusWriter = dds::Writer<edgefly::msg::RelayStatus, edgefly::msg::RelayStatusPubSubType>;
using TimingWriter = dds::Writer<edgefly::msg::LoopTiming, edgefly::msg::LoopTimingPubSubType>;
using AttWriter = dds::Writer<mav_msgs::msg::RollPitchYawrateThrust, mav_msgs::msg::RollPitchYawrateThrustPubSubType>;
using SetpointWriter = dds::Writer<geometry_msgs::msg::PoseStamped, geometry_msgs::msg::PoseStampedPubSubType>;
using CmdReader = dds::Reader<edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType>;

}  // namespace

struct FleetSim::Impl {
  struct Sim {
    VehicleSlot where;
    reference::Params trajectory_params;
    reference::Trajectory trajectory;
    vehicle::Vehicle vehicle;
    relay::Relay relay;
    DeadlineMonitor deadline;
    Eigen::Vector2d centre_xy;
    bool rotate_yaw = false;

    std::mutex mutex;  // the tick thread vs the command listener
    std::optional<TimeNs> t0_ns;            // trajectory clock start (wall)
    std::optional<TimeNs> first_command_ns;
    std::optional<TimeNs> last_accepted_ns;
    recorder::GapStats gap;  // between accepted commands in the statistics window
    double window_s = 0.0;                  // [s] length of the statistics window (first command + warm-up .. end)
    relay::RelayState last_state = relay::RelayState::kWait;
    std::vector<std::string> state_sequence{"WAIT"};
    std::uint64_t timed = 0, complete = 0, cmd_rejected_by_vehicle = 0;
    std::set<std::string> controllers;
    Series rtt, exec, ttre, tter, solve, err, err_after;
    struct Track {
      double t_s;
      Eigen::Vector3d p, ref;
    };
    std::vector<Track> track;

    ReferencePreview preview;
    nav_msgs::msg::Odometry odom_msg;
    trajectory_msgs::msg::MultiDOFJointTrajectory ref_msg;
    edgefly::msg::RelayStatus status_msg;
    edgefly::msg::LoopTiming timing_msg;
    mav_msgs::msg::RollPitchYawrateThrust att_msg;
    geometry_msgs::msg::PoseStamped setpoint_msg;
    std::unique_ptr<OdomWriter> odom_writer;
    std::unique_ptr<RefWriter> ref_writer;
    std::unique_ptr<StatusWriter> status_writer;
    std::unique_ptr<TimingWriter> timing_writer;
    std::unique_ptr<AttWriter> att_writer;
    std::unique_ptr<SetpointWriter> setpoint_writer;
    std::unique_ptr<CmdReader> cmd_reader;

    Sim(const VehicleSlot& w, const reference::Params& tp, const vehicle::VehicleParams& vp, const vehicle::SimParams& sp,
        const relay::Params& rp, TimeNs period_ns, std::size_t cap)
        : where(w),
          trajectory_params(tp),
          trajectory(reference::Trajectory::from_params(tp)),
          vehicle(vp, sp),
          relay(rp, host_id()),
          deadline(period_ns),
          centre_xy(tp.centre_xy_m.at(0), tp.centre_xy_m.at(1)),
          rotate_yaw(tp.yaw.mode == "tangent"),
          rtt(cap), exec(cap), ttre(cap), tter(cap), solve(cap), err(cap), err_after(cap) {
      track.reserve(cap);
    }

    /// The reference at wall time t_ns, this vehicle's copy (rotated). Before the trajectory clock
    /// runs, the start point.
    ReferenceSample reference_at(TimeNs t_ns, TimeNs t0_ns) const {
      ReferenceSample s = trajectory.sample(ns_to_s(t_ns - t0_ns));
      rotate_sample(s, centre_xy, where.phase_rad, rotate_yaw);
      return s;
    }
  };

  app::Context& ctx;
  FleetSimConfig config;
  std::vector<std::unique_ptr<Sim>> sims;
  TimeNs period_ns;
  int preview_count;
  int ref_every, status_every;
  std::string frame_id = "world";
  metrics::Registry registry{{{"component", "fleet_sim"}}};
  std::unique_ptr<metrics::HttpEndpoint> http;
  std::vector<metrics::Gauge*> m_state;
  metrics::Gauge* m_overruns = nullptr;
  std::uint64_t overruns = 0;
  Series lateness_ms;
  double sim_thread_cpu_s = 0.0;
  app::RateLimitedLog warn_log{1.0};

  Impl(app::Context& c, const FleetSimConfig& cfg)
      : ctx(c), config(cfg), lateness_ms(static_cast<std::size_t>(
                                 std::min(360000.0, (ctx.options().duration_s > 0 ? ctx.options().duration_s + 30 : 600) *
                                                        cfg.odometry_rate_hz * cfg.fleet.vehicles))) {
    period_ns = static_cast<TimeNs>(std::llround(1e9 / config.odometry_rate_hz));
    preview_count = reference::preview_count(config.trajectory);
    ref_every = std::max(1, static_cast<int>(std::lround(config.odometry_rate_hz / config.reference_rate_hz)));
    status_every = std::max(1, static_cast<int>(std::lround(config.odometry_rate_hz / config.status_rate_hz)));
    if (auto e = relay::validate(config.relay); !e.empty()) throw params::ConfigError(params::join(e));

    vehicle::VehicleParams vp;
    const std::string urdf_path = ctx.resolve_path(config.urdf);
    try {
      vp = vehicle::load_urdf_file(urdf_path, config.urdf_options);
    } catch (const vehicle::UrdfError& e) {
      throw params::ConfigError(std::string("urdf: ") + e.what());
    }
    // Where vehicle 1 starts: on the ground (sim.initial_p_W's z) below the curve's t = 0 point.
    reference::Params base = config.trajectory;
    base.ramp.duration_s = 0.0;
    const ReferenceSample curve0 = reference::Trajectory::from_params(base).sample(0.0);
    const Eigen::Vector3d spawn0(curve0.p_W.x(), curve0.p_W.y(), config.sim.initial_p_W.at(2));
    const double expect_s = ctx.options().duration_s > 0 ? ctx.options().duration_s + 30.0 : 600.0;
    const auto cap = static_cast<std::size_t>(std::min(expect_s * config.odometry_rate_hz, 360000.0));
    std::vector<std::string> errors;
    for (const auto& w : layout(config.fleet)) {
      reference::Params tp = config.trajectory;
      tp.altitude_m += w.altitude_offset_m;
      tp.helix.z_start_m += w.altitude_offset_m;
      tp.helix.z_end_m += w.altitude_offset_m;
      tp.start.p_m = {spawn0.x(), spawn0.y(), spawn0.z()};  // unrotated: the copy is rotated as a whole
      tp.start.yaw_rad = config.sim.initial_yaw_rad;
      if (auto e = reference::validate(tp); !e.empty()) {
        for (auto& s : e) errors.push_back(w.ns + " (altitude " + std::to_string(tp.altitude_m) + " m): " + s);
        continue;
      }
      vehicle::SimParams sp = config.sim;
      const Eigen::Vector2d c(tp.centre_xy_m.at(0), tp.centre_xy_m.at(1));
      const Eigen::Vector3d spawn = rotate_point(spawn0, c, w.phase_rad);
      sp.initial_p_W = {spawn.x(), spawn.y(), spawn.z()};
      sp.noise.seed += w.index;  // independent noise per vehicle
      sp.wind.seed += w.index;
      sims.push_back(std::make_unique<Sim>(w, tp, vp, sp, config.relay, period_ns, cap));
    }
    if (!errors.empty())
      throw params::ConfigError(params::join(errors) +
                                "\n(lower fleet.altitude_step_m or altitude_m, or lengthen ramp.duration_s)");
  }

  void create_endpoints() {
    auto& p = ctx.participant();
    m_overruns = &registry.gauge("edgefly_fleet_sim_overruns", "vehicle ticks later than one period (skipped)");
    for (auto& sp : sims) {
      Sim& s = *sp;
      const std::string& ns = s.where.ns;
      m_state.push_back(&registry.gauge("edgefly_relay_state", "0 WAIT 1 NOMINAL 2 COAST 3 FALLBACK 4 LAND 5 DISARMED",
                                        "vehicle=\"" + ns + "\""));
      s.preview.samples.reserve(static_cast<std::size_t>(preview_count));
      s.odom_writer = std::make_unique<OdomWriter>(p, dds::topic_name(ns, "odometry"), dds::Qos::state());
      s.ref_writer = std::make_unique<RefWriter>(p, dds::topic_name(ns, "reference"), dds::Qos::state());
      s.status_writer = std::make_unique<StatusWriter>(p, dds::topic_name(ns, "relay/status"), dds::Qos::status());
      s.timing_writer = std::make_unique<TimingWriter>(p, dds::topic_name(ns, "relay/loop_timing"), dds::Qos::stream(50));
      if (config.publish_attitude)
        s.att_writer = std::make_unique<AttWriter>(p, dds::topic_name(ns, "command/roll_pitch_yawrate_thrust"), dds::Qos::state());
      if (config.publish_setpoint)
        s.setpoint_writer = std::make_unique<SetpointWriter>(p, dds::topic_name(ns, "setpoint"), dds::Qos::state());
      s.cmd_reader = std::make_unique<CmdReader>(p, dds::topic_name(ns, "mpc/command"), dds::Qos::command(),
                                                 [this, &s](const edgefly::msg::MpcCommand& m, const dds::SampleMeta&) {
                                                   on_command(s, m);
                                                 });
    }
  }

  bool in_window(const Sim& s, TimeNs now) const {
    return s.first_command_ns && ns_to_s(now - *s.first_command_ns) >= config.stats_warmup_s;
  }

  void on_command(Sim& s, const edgefly::msg::MpcCommand& m) {
    const TimeNs now = now_wall_ns();
    const relay::MpcCommand cmd = relay::from_msg(m);
    std::lock_guard<std::mutex> lock(s.mutex);
    const relay::CommandResult r = s.relay.on_command(cmd, now);
    if (!r.verdict.accepted()) {
      // The round trip of a command rejected for coverage is still a measurement (robot clock, exact):
      // feed it back, or an overestimated delay makes the MPC start every plan too late to be
      // accepted and never hears a smaller RTT (see rtt_filter.hpp). Not split: ttre/tter NaN.
      if (*r.verdict.reason == relay::RejectReason::kCoverage) {
        auto& tm = s.timing_msg;
        tm.header().stamp(convert::to_msg_time(now));
        tm.controller_id(cmd.controller_id);
        tm.seq(cmd.seq);
        tm.t_ttre_ms(NAN);
        tm.t_exec_ms(ns_to_s(cmd.send_ns - cmd.odom_receive_ns) * 1e3);
        tm.t_tter_ms(NAN);
        tm.rtt_ms(ns_to_s(now - cmd.odom_stamp_ns) * 1e3);
        tm.solve_ms(ns_to_s(cmd.solve_end_ns - cmd.solve_start_ns) * 1e3);
        tm.clock_offset_ms(NAN);
        tm.offset_exact(false);
        s.timing_writer->write(tm);
      }
      warn_log.warn(ctx.log(), "{}: command {}#{} rejected: {} ({}; plan starts {:.1f} ms from now, delay compensation {:.1f} ms, "
                    "odometry {:.1f} ms old)", s.where.ns, cmd.controller_id, cmd.seq, relay::to_string(*r.verdict.reason),
                    r.verdict.detail, ns_to_s(cmd.plan_start_ns - now) * 1e3, cmd.delay_compensation_s * 1e3,
                    ns_to_s(now - cmd.odom_stamp_ns) * 1e3);
      return;
    }
    if (!s.first_command_ns) s.first_command_ns = now;
    const bool window = in_window(s, now);
    if (window && s.last_accepted_ns) s.gap.add(ns_to_s(now - *s.last_accepted_ns) * 1e3);
    s.last_accepted_ns = now;
    s.controllers.insert(cmd.controller_id);
    if (!r.timing) return;
    const auto& t = *r.timing;
    s.deadline.on_command(cmd.odom_stamp_ns, now);
    if (window) {
      ++s.timed;
      if (recorder::chain_complete(t.t_ttre_ms, t.t_exec_ms, t.t_tter_ms, t.rtt_ms)) ++s.complete;
      s.rtt.add(t.rtt_ms);
      s.exec.add(t.t_exec_ms);
      s.ttre.add(t.t_ttre_ms);
      s.tter.add(t.t_tter_ms);
      s.solve.add(t.solve_ms);
    }
    relay::to_msg(t, now, s.timing_msg);
    s.timing_writer->write(s.timing_msg);  // the MPC's delay compensation feeds on it
  }

  /// One control period of one vehicle: relay output -> vehicle physics -> odometry, reference.
  void tick(std::size_t i, std::uint64_t cycle) {
    Sim& s = *sims[i];
    const TimeNs now = now_wall_ns();
    const bool send_ref = cycle % static_cast<std::uint64_t>(ref_every) == 0;
    const bool send_status = cycle % static_cast<std::uint64_t>(status_every) == 0;
    OdometrySample odom;
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      // 1. relay: the buffered plan at now (or the failsafe) -> the vehicle's flight controller
      AttitudeThrustCommand cmd = s.relay.tick(now);
      if (s.relay.state() != s.last_state) {
        ctx.log().info("{}: relay {} -> {}", s.where.ns, relay::to_string(s.last_state), relay::to_string(s.relay.state()));
        s.last_state = s.relay.state();
        s.state_sequence.emplace_back(relay::to_string(s.last_state));
      }
      m_state[i]->set(static_cast<double>(s.relay.state()));
      if (!s.t0_ns && s.relay.state() == relay::RelayState::kNominal) s.t0_ns = now + s_to_ns(config.start_delay_s);
      if (!s.vehicle.apply(cmd)) ++s.cmd_rejected_by_vehicle;
      if (s.att_writer) {
        convert::to_msg(cmd, s.att_msg);
        s.att_writer->write(s.att_msg);
      }
      // 2. physics over one period (1/sim.rate_hz RK4 substeps)
      s.vehicle.advance(ns_to_s(period_ns));
      odom = s.vehicle.odometry(now_wall_ns());
      s.relay.on_odometry(odom, odom.stamp_ns);
      s.deadline.on_cycle(odom.stamp_ns, in_window(s, odom.stamp_ns));
      // 3. reference: held at the start until the trajectory clock runs
      const TimeNs t0 = s.t0_ns ? *s.t0_ns : now + s_to_ns(config.start_delay_s);
      if (send_ref) {
        const TimeNs dt_ns = s_to_ns(config.trajectory.preview.dt_s);
        const TimeNs since = std::max<TimeNs>(0, now - t0);
        const TimeNs stamp = t0 + (since / dt_ns) * dt_ns;  // on the trajectory's grid, as the generator does
        reference::fill_preview(s.trajectory, t0, stamp, config.trajectory.preview.dt_s, preview_count, s.preview);
        for (auto& rs : s.preview.samples) rotate_sample(rs, s.centre_xy, s.where.phase_rad, s.rotate_yaw);
        s.relay.on_reference_point(s.preview.samples.front().p_W, s.preview.samples.front().yaw_rad);
        convert::to_msg(s.preview, frame_id, s.ref_msg);
        if (s.setpoint_writer) convert::to_msg(s.preview.samples.front(), frame_id, s.setpoint_msg);
      }
      // 4. tracking error against this vehicle's reference at the odometry stamp
      if (s.t0_ns) {
        const ReferenceSample r = s.reference_at(odom.stamp_ns, t0);
        const double e = (r.p_W - odom.p_W).norm();
        s.err.add(e);
        if (ns_to_s(odom.stamp_ns - t0) >= s.trajectory.ramp_duration_s() + config.settle_s) s.err_after.add(e);
        if (config.tracking_csv && s.track.size() < s.track.capacity())
          s.track.push_back({ns_to_s(odom.stamp_ns - t0), odom.p_W, r.p_W});
      }
      if (send_status) {
        const auto& c = s.relay.counters();
        auto& st = s.status_msg;
        st.header().stamp(convert::to_msg_time(now));
        st.state(static_cast<std::uint8_t>(s.relay.state()));
        st.active_controller(s.relay.active_controller_id());
        st.state_changes(s.relay.state_changes());
        st.controller_switches(s.relay.controller_switches());
        st.accepted(c.accepted);
        st.rejected_stale(c.rejected_by(relay::RejectReason::kStale));
        st.rejected_order(c.rejected_by(relay::RejectReason::kOrder));
        st.rejected_nonfinite(c.rejected_by(relay::RejectReason::kNonFinite));
        st.rejected_range(c.rejected_by(relay::RejectReason::kRange));
        st.rejected_coverage(c.rejected_by(relay::RejectReason::kCoverage));
        st.odom_rejected(c.odom_rejected);
        st.last_command_age_ms(s.relay.last_command_age_ms());
      }
    }
    // 5. publish (outside the lock: the command listener must not wait for DDS writes); the
    // reference first, so the MPC has the newest preview when the odometry triggers its solve.
    if (send_ref) {
      s.ref_writer->write(s.ref_msg);
      if (s.setpoint_writer) s.setpoint_writer->write(s.setpoint_msg);
    }
    convert::to_msg(odom, frame_id, s.where.ns + "/base_link", s.odom_msg);
    s.odom_writer->write(s.odom_msg);
    if (send_status) s.status_writer->write(s.status_msg);
  }

  void sim_loop() {
    if (const std::string e = pin_current_thread(parse_cpu_list(config.sched.worker_cpus)); !e.empty())
      ctx.log().warn("sched.worker_cpus: {} (running unpinned)", e);
    if (const std::string e = apply_priority(config.sched); !e.empty())
      ctx.log().warn("sched.policy/priority/nice not applied: {} (running at normal priority)", e);
    const std::size_t n = sims.size();
    const TimeNs slot_ns = config.stagger ? period_ns / static_cast<TimeNs>(n) : 0;
    const TimeNs start = now_mono_ns() + 50'000'000;
    std::uint64_t cycle = 0;
    while (!ctx.shutdown_requested()) {
      for (std::size_t i = 0; i < n && !ctx.shutdown_requested(); ++i) {
        const TimeNs due = start + static_cast<TimeNs>(cycle) * period_ns + static_cast<TimeNs>(i) * slot_ns;
        TimeNs now = now_mono_ns();
        if (due > now) {
          timespec ts{static_cast<time_t>(due / 1'000'000'000), static_cast<long>(due % 1'000'000'000)};
          while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
          }
          now = now_mono_ns();
        }
        lateness_ms.add(ns_to_s(now - due) * 1e3);
        tick(i, cycle);
      }
      ++cycle;
      // Fell behind by more than a period: skip the missed cycles instead of bursting through them.
      const TimeNs behind = now_mono_ns() - (start + static_cast<TimeNs>(cycle) * period_ns);
      if (behind > period_ns) {
        const auto skip = static_cast<std::uint64_t>(behind / period_ns);
        cycle += skip;
        overruns += skip;
        m_overruns->set(static_cast<double>(overruns));
      }
    }
    sim_thread_cpu_s = thread_cpu_s();
  }

  metrics::Health health() {
    std::string bad;
    for (auto& sp : sims) {
      std::lock_guard<std::mutex> lock(sp->mutex);
      const auto st = sp->relay.state();
      if (st != relay::RelayState::kWait && st != relay::RelayState::kNominal)
        bad += (bad.empty() ? "" : ", ") + sp->where.ns + " " + relay::to_string(st);
    }
    // Failsafe states are the relay doing its job: report them, stay "healthy" like the relay does.
    return {true, bad.empty() ? std::to_string(sims.size()) + " vehicles WAIT/NOMINAL" : "failsafe: " + bad};
  }

  void run() {
    const auto process_cpus = parse_cpu_list(config.sched.process_cpus);
    if (const std::string e = pin_process(process_cpus); !e.empty())
      ctx.log().warn("sched.process_cpus: {} (running unpinned)", e);
    if (config.sched.scope == "process")
      if (const std::string e = apply_priority(config.sched); !e.empty())
        ctx.log().warn("sched.scope process: {} (running at normal priority)", e);
    create_endpoints();
    if (ctx.options().metrics_port != 0) {
      http = std::make_unique<metrics::HttpEndpoint>(ctx.options().metrics_bind, ctx.options().metrics_port, registry,
                                                     [this] { return health(); });
      ctx.log().info("serving /healthz and /metrics on http://{}:{}", ctx.options().metrics_bind, http->port());
    }
    ctx.log().info("{} vehicles ({} .. {}): {} at {:.2f} m + {:.2f} m per vehicle, phases {}; {} Hz odometry, ticks {}; "
                   "waiting for rt/<ns>/mpc/command ...",
                   sims.size(), sims.front()->where.ns, sims.back()->where.ns, config.trajectory.type,
                   config.trajectory.altitude_m, config.fleet.altitude_step_m,
                   config.fleet.phase_shift ? "spread" : "equal", config.odometry_rate_hz,
                   config.stagger ? "staggered" : "aligned");
    std::thread loop([this] { sim_loop(); });
    ctx.wait_for_shutdown();
    loop.join();
    for (auto& s : sims) s->cmd_reader.reset();  // no listener into a vehicle from here on
    const TimeNs end = now_wall_ns();
    for (auto& s : sims) {
      std::lock_guard<std::mutex> lock(s->mutex);
      s->deadline.finish(end);
      if (s->first_command_ns)
        s->window_s = std::max(0.0, ns_to_s(end - *s->first_command_ns) - config.stats_warmup_s);
    }
    report();
  }

  nlohmann::json vehicle_summary(Sim& s) {
    const auto& c = s.relay.counters();
    const auto e = recorder::summarize(s.err.v), ea = recorder::summarize(s.err_after.v);
    const auto chain = recorder::chain_fraction(s.timed, s.complete);
    std::set<std::string> visited(s.state_sequence.begin(), s.state_sequence.end());
    const auto& d = s.deadline.counts();
    nlohmann::json j;
    j["namespace"] = s.where.ns;
    j["source"] = "edgefly-fleet-sim";
    j["duration_s"] = ctx.elapsed_s();
    j["layout"] = {{"index", s.where.index}, {"altitude_m", s.trajectory_params.altitude_m},
                   {"phase_rad", s.where.phase_rad}, {"type", s.trajectory_params.type}};
    j["timing"] = {{"rtt_ms", stats_json(s.rtt.v)}, {"t_ttre_ms", stats_json(s.ttre.v)},
                   {"t_exec_ms", stats_json(s.exec.v)}, {"t_tter_ms", stats_json(s.tter.v)},
                   {"solve_ms", stats_json(s.solve.v)}, {"commands_seen", s.timed}, {"commands_timed", s.complete},
                   {"complete_chain_fraction", chain.fraction},
                   {"warmup_s", config.stats_warmup_s}};
    j["deadline"] = {{"period_ms", ns_to_s(period_ns) * 1e3}, {"cycles", d.cycles}, {"on_time", d.on_time},
                     {"late", d.late}, {"missed", d.missed}, {"misses", d.misses()}, {"miss_fraction", d.miss_fraction()},
                     {"window_s", s.window_s},
                     {"expected_cycles", s.window_s * config.odometry_rate_hz}};
    j["tracking"] = {{"samples", e.count}, {"rms_error_m", e.rms}, {"max_error_m", e.max},
                     {"rms_error_after_ramp_m", ea.rms}, {"max_error_after_ramp_m", ea.max},
                     {"samples_after_ramp", ea.count}, {"settle_s", config.settle_s}};
    j["relay"] = {{"states_visited", std::vector<std::string>(visited.begin(), visited.end())},
                  {"state_sequence", s.state_sequence},
                  {"final_state", relay::to_string(s.relay.state())},
                  {"accepted", c.accepted},
                  {"rejected", {{"stale", c.rejected_by(relay::RejectReason::kStale)},
                                {"order", c.rejected_by(relay::RejectReason::kOrder)},
                                {"nonfinite", c.rejected_by(relay::RejectReason::kNonFinite)},
                                {"range", c.rejected_by(relay::RejectReason::kRange)},
                                {"coverage", c.rejected_by(relay::RejectReason::kCoverage)}}},
                  {"controller_switches", s.relay.controller_switches()},
                  {"active_controllers", std::vector<std::string>(s.controllers.begin(), s.controllers.end())},
                  {"max_command_gap_ms", s.gap.max_ms},
                  {"command_gap_intervals", s.gap.intervals}};
    j["vehicle"] = {{"commands_rejected", s.cmd_rejected_by_vehicle}, {"state_resets", s.vehicle.state_resets()}};
    return j;
  }

  void report() {
    namespace fs = std::filesystem;
    nlohmann::json fleet_json;
    double user_s = 0, sys_s = 0;
    process_cpu_s(&user_s, &sys_s);
    const auto late = recorder::summarize(lateness_ms.v);
    fleet_json["process"] = {{"executable", "edgefly-fleet-sim"}, {"wall_s", ctx.elapsed_s()}, {"cpu_user_s", user_s},
                             {"cpu_system_s", sys_s}, {"cpu_pct", 100.0 * (user_s + sys_s) / std::max(1e-9, ctx.elapsed_s())},
                             {"sim_thread_cpu_s", sim_thread_cpu_s}, {"tick_lateness_ms", stats_json(lateness_ms.v)},
                             {"overrun_cycles", overruns}, {"stagger", config.stagger}};
    nlohmann::json vehicles = nlohmann::json::object();
    for (auto& sp : sims) {
      Sim& s = *sp;
      const nlohmann::json j = vehicle_summary(s);
      vehicles[s.where.ns] = j;
      ctx.log().info("{}: relay {}, RMS after ramp {:.3f} m, RTT median {:.2f} ms p99 {:.2f} ms, deadline misses {}/{}",
                     s.where.ns, j["relay"]["final_state"].get<std::string>(),
                     j["tracking"]["rms_error_after_ramp_m"].get<double>(), j["timing"]["rtt_ms"]["median"].get<double>(),
                     j["timing"]["rtt_ms"]["p99"].get<double>(), j["deadline"]["misses"].get<std::uint64_t>(),
                     j["deadline"]["cycles"].get<std::uint64_t>());
      if (config.output_dir.empty()) continue;
      const fs::path dir = fs::path(config.output_dir) / s.where.ns;
      fs::create_directories(dir);
      std::ofstream(dir / "summary.json") << j.dump(2) << "\n";
      if (config.tracking_csv) {
        std::ofstream t(dir / "tracking.csv");
        t << "t_s,x_m,y_m,z_m,x_ref_m,y_ref_m,z_ref_m,error_m\n";
        for (const auto& r : s.track)
          t << r.t_s << "," << r.p.x() << "," << r.p.y() << "," << r.p.z() << "," << r.ref.x() << "," << r.ref.y() << ","
            << r.ref.z() << "," << (r.p - r.ref).norm() << "\n";
      }
    }
    ctx.log().info("sim thread: {:.1f} % CPU, tick lateness median {:.3f} ms p99 {:.3f} ms, {} overrun cycles",
                   100.0 * sim_thread_cpu_s / std::max(1e-9, ctx.elapsed_s()), late.median, late.p99, overruns);
    fleet_json["vehicles"] = vehicles;
    if (!config.output_dir.empty()) {
      fs::create_directories(config.output_dir);
      std::ofstream(fs::path(config.output_dir) / "fleet_sim.json") << fleet_json.dump(2) << "\n";
      ctx.log().info("wrote {}/fleet_sim.json and {} vehicle folders", config.output_dir, sims.size());
    }
  }
};

FleetSim::FleetSim(app::Context& ctx, const FleetSimConfig& config) : impl_(std::make_unique<Impl>(ctx, config)) {}
FleetSim::~FleetSim() = default;
void FleetSim::run() { impl_->run(); }

}  // namespace edgefly::fleet
