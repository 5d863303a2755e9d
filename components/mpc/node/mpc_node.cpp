// The MPC node (see mpc_node.hpp): odometry and reference in, the plan out, through MpcCycle (the
// input checks, the rate limit, the delay-compensation feedback, the conversions), with the
// hot-standby QoS.
#include "mpc_node.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/mpc/mpc_endpoints.hpp"
#include "edgefly/mpc/mpc_cycle.hpp"

#include <condition_variable>
#include <mutex>

namespace edgefly::mpc {

void NodeConfig::bind(params::Table& t) {
  mpc::bind(t, mpc);
  mpc::bind(t, gate);
  t.add("controller_id", &controller_id, "replica name carried in every command (hot standby: distinct per replica)");
  t.add("exclusive_ownership", &exclusive_ownership, "hot standby: EXCLUSIVE ownership on the command topic");
  t.add("ownership_strength", &ownership_strength, "ownership strength; the strongest live replica wins", 0, 1 << 30);
  t.add("liveliness_lease_s", &liveliness_lease_s, "MANUAL_BY_TOPIC lease of the command writer with exclusive ownership", 0.005, 10.0);
  t.add("command_deadline_s", &command_deadline_s,
        "offered DEADLINE of the command writer with exclusive ownership (must be <= the relay's command_deadline_s)",
        0.005, 1.0);
  t.rule([this]() -> std::optional<std::string> {
    // A deadline shorter than the solve period is missed by every command: ownership would flap.
    if (exclusive_ownership && command_deadline_s < 1.0 / gate.rate_hz)
      return "command_deadline_s=" + std::to_string(command_deadline_s) + ": below the solve period 1/rate_hz=" +
             std::to_string(1.0 / gate.rate_hz) + " s (use about 2/rate_hz, and the same or more on the relay)";
    return std::nullopt;
  });
  t.add("health_timeout_s", &health_timeout_s, "/healthz fails if odometry arrives but no solve happened for this long", 0.05, 60.0);
  t.add("diagnostics_every", &diagnostics_every,
        "publish mpc/diagnostics on every K-th solve and at once on a solve that is not OK or after a rejected input "
        "(1 = every solve; the command itself carries status, iterations and cost)",
        1, 1000);
  t.add("solve_in_receive_thread", &solve_in_receive_thread,
        "solve in the DDS callback that accepted the odometry, saving a thread hand-off (a wake-up and a "
        "context switch) per cycle; the other inputs' callbacks wait meanwhile (false: solve on the node's thread)");
}

struct MpcNode::Impl {
  app::Context& ctx;
  NodeConfig config;

  // The cycle's input side is written by DDS listener threads under `mutex`; its solve side runs
  // on one thread: the DDS receive thread (solve_in_receive_thread) or the node's own.
  std::mutex mutex;
  std::condition_variable cv;
  MpcCycle cycle;
  bool announced = false;  // the solving thread's "inputs arrived" line
  metrics::Gauge& m_cmd_readers;
  app::RateLimitedLog warn_log{1.0};

  MpcEndpoints io;  // destroyed first: no listener runs into the members above

  Impl(app::Context& c, const NodeConfig& cfg)
      : ctx(c),
        config(cfg),
        cycle(cfg.mpc, cfg.gate, CycleOptions{cfg.controller_id, host_id(), cfg.diagnostics_every}, c.metrics(), ""),
        m_cmd_readers(c.metrics().gauge("edgefly_mpc_command_readers_matched",
                                        "command readers matched (the relay, a recorder; 0: nobody takes this replica's plans)")) {
    auto& p = ctx.participant();
    dds::Qos cq = config.exclusive_ownership ? dds::Qos::command_standby(config.command_deadline_s) : dds::Qos::command();
    if (config.exclusive_ownership) {
      cq.ownership_strength = config.ownership_strength;
      cq.liveliness_lease_s = config.liveliness_lease_s;
    }
    // A standby replica is only a standby once the relay has matched it: say when that changes.
    io.cmd_writer = std::make_unique<dds::MpcCommandWriter>(p, ctx.topic("mpc/command"), cq, [this](int matched, int was) {
      m_cmd_readers.set(matched);
      ctx.log().info("{} command reader(s) matched on {} (was {})", matched, ctx.topic("mpc/command"), was);
    });
    c.metrics()
        .gauge("edgefly_mpc_replica_info", "this replica: controller id, ownership (value = ownership strength)",
               "controller=\"" + config.controller_id + "\",ownership=\"" +
                   (config.exclusive_ownership ? "exclusive" : "shared") + "\"")
        .set(config.exclusive_ownership ? config.ownership_strength : 0);
    io.diag_writer = std::make_unique<dds::MpcDiagnosticsWriter>(p, ctx.topic("mpc/diagnostics"), dds::Qos::stream(10));
    io.odom_reader = std::make_unique<dds::OdometryReader>(p, ctx.topic("odometry"), dds::Qos::state(),
                                                        [this](const nav_msgs::msg::Odometry& m, const dds::SampleMeta&) {
                                                          on_odometry(m);
                                                          if (config.solve_in_receive_thread) solve_if_due();
                                                        });
    io.ref_reader = std::make_unique<dds::ReferenceReader>(
        p, ctx.topic("reference"), dds::Qos::state(),
        [this](const trajectory_msgs::msg::MultiDOFJointTrajectory& m, const dds::SampleMeta&) { on_reference(m); });
    io.timing_reader = std::make_unique<dds::LoopTimingReader>(
        p, ctx.topic("relay/loop_timing"), dds::Qos::timing_feedback(),
        [this](const edgefly::msg::LoopTiming& m, const dds::SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex);
          cycle.on_loop_timing(m);
        });
    if (auto why = io.read_relay_status(p, ctx.topic("relay/status"),
                                        [this](const edgefly::msg::RelayStatus& m, const dds::SampleMeta&) {
                                          std::lock_guard<std::mutex> lock(mutex);
                                          if (!cycle.on_relay_status(m))
                                            warn_log.warn(ctx.log(), "relay status refused: state {} or a "
                                                          "non-finite applied input", m.state());
                                        }))
      ctx.log().warn("{}", *why);
  }

  void on_odometry(const nav_msgs::msg::Odometry& m) {
    const TimeNs receive = now_wall_ns();
    std::lock_guard<std::mutex> lock(mutex);
    if (cycle.on_odometry(m, receive)) {
      warn_log.warn(ctx.log(), "odometry rejected: {}", cycle.describe_rejection());
      return;
    }
    if (const std::string n = cycle.take_reanchor_notice(); !n.empty()) ctx.log().warn("{}", n);
    cv.notify_one();
  }

  void on_reference(const trajectory_msgs::msg::MultiDOFJointTrajectory& m) {
    const bool ok = cycle.convert_reference(m);  // listener thread only: scratch reused
    std::lock_guard<std::mutex> lock(mutex);
    cycle.commit_reference(ok);
    if (!ok) warn_log.warn(ctx.log(), "reference rejected: empty, non-finite or unevenly spaced");
  }

  metrics::Health health() {
    std::lock_guard<std::mutex> lock(mutex);
    switch (cycle.health(now_mono_ns(), config.health_timeout_s)) {
      case MpcCycle::Health::kStuck:
        return {false, "odometry arrives but no solve for more than health_timeout_s"};
      case MpcCycle::Health::kSolving:
        return {true, "solving"};
      case MpcCycle::Health::kWaiting:
        break;
    }
    return {true, "waiting for odometry/reference"};
  }

  // One solve from the newest inputs, when an odometry sample is new and due under the rate limit.
  // Called on one thread only: the DDS receive thread (solve_in_receive_thread) or the node's own.
  void solve_if_due() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!cycle.take()) return;
    }
    if (!announced) {
      ctx.log().info("inputs arrived: solving at up to {:.0f} Hz ({})", config.gate.rate_hz,
                     config.solve_in_receive_thread ? "in the DDS receive thread" : "on the node's thread");
      announced = true;
    }
    const SolveOutcome& out = cycle.solve();
    io.cmd_writer->write(cycle.command_msg());
    if (out.diagnostics) io.diag_writer->write(cycle.diagnostics_msg());
    if (out.result->status == Status::kSafePlan)
      warn_log.warn(ctx.log(), "solver: safe plan published ({})", out.result->safe_plan_reason);
  }

  void run() {
    ctx.serve_http([this] { return health(); });
    ctx.log().info("{} ({} backend, N = {}, dt = {} s, delay compensation {}); waiting for {} and {} ...",
                   config.controller_id, config.mpc.solver, config.mpc.horizon_steps, config.mpc.dt_s,
                   config.mpc.delay_compensation ? config.gate.delay_source : "off", ctx.topic("odometry"),
                   ctx.topic("reference"));
    if (config.solve_in_receive_thread) {
      while (!ctx.sleep_or_shutdown(std::chrono::milliseconds(100))) {
      }
    } else {
      while (!ctx.shutdown_requested()) {
        {
          std::unique_lock<std::mutex> lock(mutex);
          if (!cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return cycle.ready(); })) continue;
        }
        solve_if_due();
      }
    }
    log_summary();
  }

  // The flight in one line: what was solved, and whether the relay's feedback reached this MPC.
  void log_summary() {
    std::lock_guard<std::mutex> lock(mutex);
    const Controller& c = cycle.controller();
    ctx.log().info("done: {} solves, {} safe plans; relay feedback: {} statuses taken, {} refused; {} solves "
                   "predicted with it, {} without (none fresh: delay.feedback_max_age_s)",
                   cycle.solves(), cycle.safe_plans(), cycle.feedback_taken(), cycle.feedback_refused(),
                   c.steps_with_feedback(), c.steps_without_feedback());
  }
};

MpcNode::MpcNode(app::Context& ctx, const NodeConfig& config) : impl_(std::make_unique<Impl>(ctx, config)) {}
MpcNode::~MpcNode() = default;
void MpcNode::run() { impl_->run(); }

}  // namespace edgefly::mpc
