// The multi-vehicle robot side (see fleet_sim_node.hpp).
#include "fleet_sim_node.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/common/message_io.hpp"
#include "edgefly/common/stats.hpp"
#include "edgefly/common/stats_json.hpp"
#include "vehicle_sim.hpp"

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
  vehicle::bind(t, vehicle);  // urdf, odometry_rate_hz, urdf.*, sim.* and their rate rule, as edgefly-state-publisher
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
    if (reference_rate_hz > vehicle.odometry_rate_hz)
      return "reference_rate_hz: " + std::to_string(reference_rate_hz) + " above odometry_rate_hz " +
             std::to_string(vehicle.odometry_rate_hz) + " (references are published from the vehicle tick)";
    return std::nullopt;
  });
}

namespace {


}  // namespace

struct FleetSimNode::Impl {
  /// One vehicle: its simulation (no DDS) and its endpoints.
  struct Sim {
    VehicleSim v;
    std::mutex mutex;  // the tick thread vs the command listener
    std::unique_ptr<dds::OdometryWriter> odom_writer;
    std::unique_ptr<dds::ReferenceWriter> ref_writer;
    std::unique_ptr<dds::RelayStatusWriter> status_writer;
    std::unique_ptr<dds::LoopTimingWriter> timing_writer;
    std::unique_ptr<dds::AttitudeWriter> att_writer;
    std::unique_ptr<dds::SetpointWriter> setpoint_writer;
    std::unique_ptr<dds::MpcCommandReader> cmd_reader;
    metrics::Gauge* m_state = nullptr;
    template <class... A>
    explicit Sim(A&&... a) : v(std::forward<A>(a)...) {}
  };

  app::Context& ctx;
  FleetSimConfig config;
  std::vector<std::unique_ptr<Sim>> sims;
  TimeNs period_ns;
  int ref_every, status_every;
  metrics::Gauge* m_overruns = nullptr;
  std::uint64_t overruns = 0;
  Series lateness_ms;
  double sim_thread_cpu_s = 0.0;
  app::RateLimitedLog warn_log{1.0};

  Impl(app::Context& c, const FleetSimConfig& cfg)
      : ctx(c), config(cfg), lateness_ms(static_cast<std::size_t>(
                                 std::min(360000.0, (ctx.options().duration_s > 0 ? ctx.options().duration_s + 30 : 600) *
                                                        cfg.vehicle.odometry_rate_hz * cfg.fleet.vehicles))) {
    const double rate_hz = config.vehicle.odometry_rate_hz;
    period_ns = static_cast<TimeNs>(std::llround(1e9 / rate_hz));
    ref_every = std::max(1, static_cast<int>(std::lround(rate_hz / config.reference_rate_hz)));
    status_every = std::max(1, static_cast<int>(std::lround(rate_hz / config.status_rate_hz)));
    if (auto e = relay::validate(config.relay); !e.empty()) throw params::ConfigError(params::join(e));

    const vehicle::VehicleParams vp =
        vehicle::load_vehicle_params(ctx.resolve_path(config.vehicle.urdf), config.vehicle.urdf_options);
    const vehicle::SimParams& sim = config.vehicle.sim;
    // Where vehicle 1 starts: on the ground (sim.initial_p_W's z) below the curve's t = 0 point.
    reference::Params base = config.trajectory;
    base.ramp.duration_s = 0.0;
    const ReferenceSample curve0 = reference::Trajectory::from_params(base).sample(0.0);
    const Eigen::Vector3d spawn0(curve0.p_W.x(), curve0.p_W.y(), sim.initial_p_W.at(2));
    const double expect_s = ctx.options().duration_s > 0 ? ctx.options().duration_s + 30.0 : 600.0;
    VehicleSimSettings settings;
    settings.relay = config.relay;
    settings.period_s = 1.0 / rate_hz;
    settings.start_delay_s = config.start_delay_s;
    settings.preview_dt_s = config.trajectory.preview.dt_s;
    settings.preview_count = reference::preview_count(config.trajectory);
    settings.settle_s = config.settle_s;
    settings.stats_warmup_s = config.stats_warmup_s;
    settings.tracking_csv = config.tracking_csv;
    settings.setpoint = config.publish_setpoint;
    settings.capacity = static_cast<std::size_t>(std::min(expect_s * rate_hz, 360000.0));
    std::vector<std::string> errors;
    for (const auto& w : layout(config.fleet)) {
      reference::Params tp = config.trajectory;
      tp.altitude_m += w.altitude_offset_m;
      tp.helix.z_start_m += w.altitude_offset_m;
      tp.helix.z_end_m += w.altitude_offset_m;
      tp.start.p_m = {spawn0.x(), spawn0.y(), spawn0.z()};  // unrotated: the copy is rotated as a whole
      tp.start.yaw_rad = sim.initial_yaw_rad;
      if (auto e = reference::validate(tp); !e.empty()) {
        for (auto& s : e) errors.push_back(w.ns + " (altitude " + std::to_string(tp.altitude_m) + " m): " + s);
        continue;
      }
      vehicle::SimParams sp = sim;
      const Eigen::Vector2d c(tp.centre_xy_m.at(0), tp.centre_xy_m.at(1));
      const Eigen::Vector3d spawn = rotate_point(spawn0, c, w.phase_rad);
      sp.initial_p_W = {spawn.x(), spawn.y(), spawn.z()};
      sp.noise.seed += w.index;  // independent noise per vehicle
      sp.wind.seed += w.index;
      sims.push_back(std::make_unique<Sim>(w, tp, vp, sp, settings));
    }
    if (!errors.empty())
      throw params::ConfigError(params::join(errors) +
                                "\n(lower fleet.altitude_step_m or altitude_m, or lengthen ramp.duration_s)");
  }

  void create_endpoints() {
    auto& p = ctx.participant();
    auto& registry = ctx.metrics();
    m_overruns = &registry.gauge("edgefly_fleet_sim_overruns", "vehicle ticks later than one period (skipped)");
    for (auto& sp : sims) {
      Sim& s = *sp;
      const std::string& ns = s.v.where().ns;
      s.m_state = &registry.gauge("edgefly_relay_state", wire::kRelayStateLegend, "vehicle=\"" + ns + "\"");
      s.odom_writer = std::make_unique<dds::OdometryWriter>(p, dds::topic_name(ns, "odometry"), dds::Qos::state());
      s.ref_writer = std::make_unique<dds::ReferenceWriter>(p, dds::topic_name(ns, "reference"), dds::Qos::state());
      s.status_writer = std::make_unique<dds::RelayStatusWriter>(p, dds::topic_name(ns, "relay/status"), dds::Qos::status());
      s.timing_writer =
          std::make_unique<dds::LoopTimingWriter>(p, dds::topic_name(ns, "relay/loop_timing"), dds::Qos::stream(50));
      if (config.publish_attitude)
        s.att_writer = std::make_unique<dds::AttitudeWriter>(p, dds::topic_name(ns, "command/roll_pitch_yawrate_thrust"),
                                                             dds::Qos::state());
      if (config.publish_setpoint)
        s.setpoint_writer = std::make_unique<dds::SetpointWriter>(p, dds::topic_name(ns, "setpoint"), dds::Qos::state());
      s.cmd_reader = std::make_unique<dds::MpcCommandReader>(
          p, dds::topic_name(ns, "mpc/command"), dds::Qos::command(),
          [this, &s](const edgefly::msg::MpcCommand& m, const dds::SampleMeta&) { on_command(s, m); });
    }
  }

  void on_command(Sim& s, const edgefly::msg::MpcCommand& m) {
    const TimeNs now = now_wall_ns();
    std::lock_guard<std::mutex> lock(s.mutex);
    const relay::CommandResult& r = s.v.on_command(m, now);
    // The relay core's timing: every accepted command, and plans rejected only for starting too
    // early (their round trip is still a measurement the MPC's delay compensation needs).
    if (r.timed) s.timing_writer->write(s.v.timing_msg());
    if (!r.verdict.accepted()) {
      const MpcCommand& cmd = s.v.command();
      warn_log.warn(ctx.log(), "{}: command {}#{} rejected: {} ({}; plan starts {:.1f} ms from now, delay compensation {:.1f} ms, "
                    "odometry {:.1f} ms old)", s.v.where().ns, cmd.controller_id, cmd.seq, relay::to_string(*r.verdict.reason),
                    r.verdict.detail, ns_to_s(cmd.plan_start_ns - now) * 1e3, cmd.delay_compensation_s * 1e3,
                    ns_to_s(now - cmd.odom_stamp_ns) * 1e3);
    }
  }

  /// One control period of one vehicle (VehicleSim::tick), then its messages out.
  void tick(std::size_t i, std::uint64_t cycle) {
    Sim& s = *sims[i];
    const TimeNs now = now_wall_ns();
    const bool send_ref = cycle % static_cast<std::uint64_t>(ref_every) == 0;
    const bool send_status = cycle % static_cast<std::uint64_t>(status_every) == 0;
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      const VehicleSim::Tick t = s.v.tick(now, send_ref, send_status);
      if (t.state_changed)
        ctx.log().info("{}: relay {} -> {}", s.v.where().ns, relay::to_string(t.from), relay::to_string(t.to));
      s.m_state->set(static_cast<double>(s.v.relay().state()));
      if (s.att_writer) s.att_writer->write(s.v.attitude_msg());
    }
    // Publish outside the lock (the command listener must not wait for DDS writes); the messages
    // are the tick thread's own until its next tick. The reference first, so the MPC has the newest
    // preview when the odometry triggers its solve.
    if (send_ref) {
      s.ref_writer->write(s.v.reference_msg());
      if (s.setpoint_writer) s.setpoint_writer->write(s.v.setpoint_msg());
    }
    s.odom_writer->write(s.v.odometry_msg());
    if (send_status) s.status_writer->write(s.v.status_msg());
  }

  void sim_loop() {
    for (const std::string& w : place_thread(config.sched, parse_cpu_list(config.sched.worker_cpus)))
      ctx.log().warn("{}", w);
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
      const auto st = sp->v.relay().state();
      if (st != relay::RelayState::kWait && st != relay::RelayState::kNominal)
        bad += (bad.empty() ? "" : ", ") + sp->v.where().ns + " " + relay::to_string(st);
    }
    // Failsafe states are the relay doing its job: report them, stay "healthy" like the relay does.
    return {true, bad.empty() ? std::to_string(sims.size()) + " vehicles WAIT/NOMINAL" : "failsafe: " + bad};
  }

  void run() {
    for (const std::string& w : place_process(config.sched)) ctx.log().warn("{}", w);
    create_endpoints();
    ctx.serve_http([this] { return health(); });
    ctx.log().info("{} vehicles ({} .. {}): {} at {:.2f} m + {:.2f} m per vehicle, phases {}; {} Hz odometry, ticks {}; "
                   "waiting for rt/<ns>/mpc/command ...",
                   sims.size(), sims.front()->v.where().ns, sims.back()->v.where().ns, config.trajectory.type,
                   config.trajectory.altitude_m, config.fleet.altitude_step_m,
                   config.fleet.phase_shift ? "spread" : "equal", config.vehicle.odometry_rate_hz,
                   config.stagger ? "staggered" : "aligned");
    std::thread loop([this] { sim_loop(); });
    ctx.wait_for_shutdown();
    loop.join();
    for (auto& s : sims) s->cmd_reader.reset();  // no listener into a vehicle from here on
    const TimeNs end = now_wall_ns();
    for (auto& s : sims) {
      std::lock_guard<std::mutex> lock(s->mutex);
      s->v.finish(end);
    }
    report();
  }

  nlohmann::json vehicle_summary(const VehicleSim& s) {
    const auto& c = s.relay().counters();
    const auto e = stats::summarize(s.err.v), ea = stats::summarize(s.err_after.v);
    const auto chain = recorder::chain_fraction(s.timed, s.complete);
    std::set<std::string> visited(s.state_sequence.begin(), s.state_sequence.end());
    const auto& d = s.deadline().counts();
    nlohmann::json j;
    j["namespace"] = s.where().ns;
    j["source"] = "edgefly-fleet-sim";
    j["duration_s"] = ctx.elapsed_s();
    j["layout"] = {{"index", s.where().index}, {"altitude_m", s.trajectory_params().altitude_m},
                   {"phase_rad", s.where().phase_rad}, {"type", s.trajectory_params().type}};
    j["timing"] = {{"rtt_ms", stats::summary_json(s.rtt.v)}, {"t_ttre_ms", stats::summary_json(s.ttre.v)},
                   {"t_exec_ms", stats::summary_json(s.exec.v)}, {"t_tter_ms", stats::summary_json(s.tter.v)},
                   {"solve_ms", stats::summary_json(s.solve.v)}, {"commands_seen", s.timed}, {"commands_timed", s.complete},
                   {"complete_chain_fraction", chain.fraction},
                   {"warmup_s", config.stats_warmup_s}};
    j["deadline"] = {{"period_ms", ns_to_s(period_ns) * 1e3}, {"cycles", d.cycles}, {"on_time", d.on_time},
                     {"late", d.late}, {"missed", d.missed}, {"misses", d.misses()}, {"miss_fraction", d.miss_fraction()},
                     {"window_s", s.window_s},
                     {"expected_cycles", s.window_s * config.vehicle.odometry_rate_hz}};
    j["tracking"] = {{"samples", e.count}, {"rms_error_m", e.rms}, {"max_error_m", e.max},
                     {"rms_error_after_ramp_m", ea.rms}, {"max_error_after_ramp_m", ea.max},
                     {"samples_after_ramp", ea.count}, {"settle_s", config.settle_s}};
    j["relay"] = {{"states_visited", std::vector<std::string>(visited.begin(), visited.end())},
                  {"state_sequence", s.state_sequence},
                  {"final_state", relay::to_string(s.relay().state())},
                  {"accepted", c.accepted},
                  {"rejected", {{"stale", c.rejected_by(relay::RejectReason::kStale)},
                                {"order", c.rejected_by(relay::RejectReason::kOrder)},
                                {"nonfinite", c.rejected_by(relay::RejectReason::kNonFinite)},
                                {"range", c.rejected_by(relay::RejectReason::kRange)},
                                {"coverage", c.rejected_by(relay::RejectReason::kCoverage)}}},
                  {"controller_switches", s.relay().controller_switches()},
                  {"active_controllers", std::vector<std::string>(s.controllers.begin(), s.controllers.end())},
                  {"max_command_gap_ms", s.gap.max_ms},
                  {"command_gap_intervals", s.gap.intervals}};
    j["vehicle"] = {{"commands_rejected", s.cmd_rejected_by_vehicle}, {"state_resets", s.vehicle().state_resets()}};
    return j;
  }

  void report() {
    namespace fs = std::filesystem;
    nlohmann::json fleet_json;
    double user_s = 0, sys_s = 0;
    process_cpu_s(&user_s, &sys_s);
    const auto late = stats::summarize(lateness_ms.v);
    fleet_json["process"] = {{"executable", "edgefly-fleet-sim"}, {"wall_s", ctx.elapsed_s()}, {"cpu_user_s", user_s},
                             {"cpu_system_s", sys_s}, {"cpu_pct", 100.0 * (user_s + sys_s) / std::max(1e-9, ctx.elapsed_s())},
                             {"sim_thread_cpu_s", sim_thread_cpu_s}, {"tick_lateness_ms", stats::summary_json(lateness_ms.v)},
                             {"overrun_cycles", overruns}, {"stagger", config.stagger}};
    nlohmann::json vehicles = nlohmann::json::object();
    for (auto& sp : sims) {
      const VehicleSim& s = sp->v;
      const nlohmann::json j = vehicle_summary(s);
      vehicles[s.where().ns] = j;
      ctx.log().info("{}: relay {}, RMS after ramp {:.3f} m, RTT median {:.2f} ms p99 {:.2f} ms, deadline misses {}/{}",
                     s.where().ns, j["relay"]["final_state"].get<std::string>(),
                     j["tracking"]["rms_error_after_ramp_m"].get<double>(), j["timing"]["rtt_ms"]["median"].get<double>(),
                     j["timing"]["rtt_ms"]["p99"].get<double>(), j["deadline"]["misses"].get<std::uint64_t>(),
                     j["deadline"]["cycles"].get<std::uint64_t>());
      if (config.output_dir.empty()) continue;
      const fs::path dir = fs::path(config.output_dir) / s.where().ns;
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

FleetSimNode::FleetSimNode(app::Context& ctx, const FleetSimConfig& config) : impl_(std::make_unique<Impl>(ctx, config)) {}
FleetSimNode::~FleetSimNode() = default;
void FleetSimNode::run() { impl_->run(); }

}  // namespace edgefly::fleet
