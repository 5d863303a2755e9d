// The MPC node (see mpc_node.hpp): odometry and reference in, the plan out, with the input checks,
// the rate limit, the delay-compensation feedback and the hot-standby QoS.
#include "mpc_node.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"
#include "edgefly/mpc/convert.hpp"

#include <edgefly/msg/LoopTimingPubSubTypes.h>
#include <edgefly/msg/MpcCommandPubSubTypes.h>
#include <edgefly/msg/MpcDiagnosticsPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectoryPubSubTypes.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <mutex>

namespace edgefly::mpc {

void NodeConfig::bind(params::Table& t) {
  mpc::bind(t, mpc);
  t.add("controller_id", &controller_id, "replica name carried in every command (hot standby: distinct per replica)");
  t.add("rate_hz", &rate_hz, "maximum solve rate; solves are triggered by odometry arrival", 1.0, 1000.0);
  t.add("max_odom_age_s", &max_odom_age_s,
        "odometry older than this on the edge clock is stale and rejected (0 = off; needs synchronised clocks)", 0.0, 10.0);
  t.add("delay_source", &delay_source,
        "delay compensation horizon: feedback (the relay's measured RTT), odom_age (one clock), fixed",
        {"feedback", "odom_age", "fixed"});
  t.add("fixed_delay_s", &fixed_delay_s, "delay used with delay_source fixed", 0.0, 1.0);
  t.add("exclusive_ownership", &exclusive_ownership, "hot standby: EXCLUSIVE ownership on the command topic");
  t.add("ownership_strength", &ownership_strength, "ownership strength; the strongest live replica wins", 0, 1 << 30);
  t.add("liveliness_lease_s", &liveliness_lease_s, "MANUAL_BY_TOPIC lease of the command writer with exclusive ownership", 0.005, 10.0);
  t.add("command_deadline_s", &command_deadline_s,
        "offered DEADLINE of the command writer with exclusive ownership (must be <= the relay's command_deadline_s)",
        0.005, 1.0);
  t.add("max_odom_future_s", &max_odom_future_s,
        "odometry stamped further ahead of the edge clock is rejected (0 = off; needs synchronised clocks)", 0.0, 10.0);
  t.add("odom_max_position_m", &odom_max_position_m, "odometry with |x|, |y| or |z| above this is rejected (range)",
        1.0, 1e9);
  t.add("odom_max_speed_mps", &odom_max_speed_mps, "odometry with |v_W| above this is rejected (range)", 0.1, 1e6);
  t.rule([this]() -> std::optional<std::string> {
    // A deadline shorter than the solve period is missed by every command: ownership would flap.
    if (exclusive_ownership && command_deadline_s < 1.0 / rate_hz)
      return "command_deadline_s=" + std::to_string(command_deadline_s) + ": below the solve period 1/rate_hz=" +
             std::to_string(1.0 / rate_hz) + " s (use about 2/rate_hz, and the same or more on the relay)";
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

namespace {
using OdomReader = dds::Reader<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>;
using RefReader = dds::Reader<trajectory_msgs::msg::MultiDOFJointTrajectory,
                              trajectory_msgs::msg::MultiDOFJointTrajectoryPubSubType>;
using TimingReader = dds::Reader<edgefly::msg::LoopTiming, edgefly::msg::LoopTimingPubSubType>;
using CommandWriter = dds::Writer<edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType>;
using DiagWriter = dds::Writer<edgefly::msg::MpcDiagnostics, edgefly::msg::MpcDiagnosticsPubSubType>;
}  // namespace

struct MpcNode::Impl {
  app::Context& ctx;
  NodeConfig config;
  Controller controller;
  const std::uint64_t host = host_id();

  // Inputs, written by DDS listener threads.
  std::mutex mutex;
  std::condition_variable cv;
  OdometrySample odom;          // newest accepted
  TimeNs odom_receive_ns = 0;   // edge wall clock at receipt
  bool odom_new = false;
  TimeNs last_odom_stamp_ns = 0;
  ReferencePreview ref, ref_in;  // ref_in: the listener's scratch (no allocation per message)
  ReferencePreview work_ref;     // the solve loop's copy (its storage is reused every cycle)
  bool have_ref = false;
  // The relay's measured RTT for this controller: median of the last kRttWindow samples. A mean
  // (EWMA) follows single spikes of a loaded host or a jittery link, and a plan started that far
  // ahead arrives "early" and is refused by the relay (coverage); the median ignores the spikes.
  static constexpr std::size_t kRttWindow = 15;
  std::array<double, kRttWindow> rtt_window_s{};
  std::size_t rtt_count = 0;
  double rtt_feedback_s = NAN;
  TimeNs last_input_mono_ns = 0;
  TimeNs last_solve_mono_ns = 0;
  TimeNs last_solved_stamp_ns = 0;  // odometry stamp of the last solve (rate limit)
  // 3/4 of a period: odometry at 2x rate_hz is halved, while a 100 Hz stream whose stamps jitter by
  // up to 2.5 ms is solved sample for sample.
  const TimeNs min_period_ns = static_cast<TimeNs>(0.75e9 / config.rate_hz);
  bool announced = false;  // the solving thread's "inputs arrived" line

  // Counters (also in diagnostics).
  std::uint64_t rej_nonfinite = 0, rej_stale = 0, rej_order = 0, rej_range = 0, ref_rejected = 0, failures = 0,
                solves = 0;
  // The relay orders commands per controller_id by seq. Starting from the wall clock in microseconds
  // (and +1 per command, at most rate_hz per second) keeps a restarted replica's first command newer
  // than everything its previous life sent, so a restart is accepted without touching the relay.
  std::uint64_t seq = static_cast<std::uint64_t>(now_wall_ns() / 1000);
  metrics::Counter& m_solves;
  metrics::Counter& m_odom_rejected_nonfinite;
  metrics::Counter& m_odom_rejected_stale;
  metrics::Counter& m_odom_rejected_order;
  metrics::Counter& m_odom_rejected_range;
  metrics::Counter& m_ref_rejected;
  metrics::Counter& m_safe_plans;
  metrics::Histogram& m_solve_us;
  metrics::Gauge& m_delay_s;
  metrics::Gauge& m_cmd_readers;
  app::RateLimitedLog warn_log{1.0};

  edgefly::msg::MpcCommand cmd_msg;  // reused: plan storage allocated once
  edgefly::msg::MpcDiagnostics diag_msg;
  std::unique_ptr<CommandWriter> cmd_writer;
  std::unique_ptr<DiagWriter> diag_writer;
  std::unique_ptr<OdomReader> odom_reader;
  std::unique_ptr<RefReader> ref_reader;
  std::unique_ptr<TimingReader> timing_reader;

  Impl(app::Context& c, const NodeConfig& cfg)
      : ctx(c),
        config(cfg),
        controller(cfg.mpc),
        m_solves(c.metrics().counter("edgefly_mpc_solves_total", "solves")),
        m_odom_rejected_nonfinite(c.metrics().counter("edgefly_mpc_odom_rejected_total", "odometry rejected", "reason=\"nonfinite\"")),
        m_odom_rejected_stale(c.metrics().counter("edgefly_mpc_odom_rejected_total", "odometry rejected", "reason=\"stale\"")),
        m_odom_rejected_order(c.metrics().counter("edgefly_mpc_odom_rejected_total", "odometry rejected", "reason=\"order\"")),
        m_odom_rejected_range(c.metrics().counter("edgefly_mpc_odom_rejected_total", "odometry rejected", "reason=\"range\"")),
        m_ref_rejected(c.metrics().counter("edgefly_mpc_reference_rejected_total", "reference messages rejected")),
        m_safe_plans(c.metrics().counter("edgefly_mpc_safe_plans_total", "solves that published the hover safe plan")),
        m_solve_us(c.metrics().histogram("edgefly_mpc_solve_time_us", "solver wall time",
                                         {50, 100, 150, 200, 250, 300, 400, 500, 750, 1000, 2000, 5000, 10000})),
        m_delay_s(c.metrics().gauge("edgefly_mpc_delay_compensation_s", "delay the state was predicted ahead")),
        m_cmd_readers(c.metrics().gauge("edgefly_mpc_command_readers_matched",
                                        "command readers matched (the relay, a recorder; 0: nobody takes this replica's plans)")) {
    cmd_msg.plan().reserve(static_cast<std::size_t>(kMaxHorizonSteps));
    cmd_msg.controller_id(config.controller_id);
    cmd_msg.edge_host_id(host);
    cmd_msg.header().frame_id("world");
    diag_msg.controller_id(config.controller_id);
    diag_msg.backend(config.mpc.solver);

    auto& p = ctx.participant();
    dds::Qos cq = config.exclusive_ownership ? dds::Qos::command_standby(config.command_deadline_s) : dds::Qos::command();
    if (config.exclusive_ownership) {
      cq.ownership_strength = config.ownership_strength;
      cq.liveliness_lease_s = config.liveliness_lease_s;
    }
    // A standby replica is only a standby once the relay has matched it: say when that changes.
    cmd_writer = std::make_unique<CommandWriter>(p, ctx.topic("mpc/command"), cq, [this](int matched, int was) {
      m_cmd_readers.set(matched);
      ctx.log().info("{} command reader(s) matched on {} (was {})", matched, ctx.topic("mpc/command"), was);
    });
    c.metrics()
        .gauge("edgefly_mpc_replica_info", "this replica: controller id, ownership (value = ownership strength)",
               "controller=\"" + config.controller_id + "\",ownership=\"" +
                   (config.exclusive_ownership ? "exclusive" : "shared") + "\"")
        .set(config.exclusive_ownership ? config.ownership_strength : 0);
    diag_writer = std::make_unique<DiagWriter>(p, ctx.topic("mpc/diagnostics"), dds::Qos::stream(10));
    odom_reader = std::make_unique<OdomReader>(p, ctx.topic("odometry"), dds::Qos::state(),
                                               [this](const nav_msgs::msg::Odometry& m, const dds::SampleMeta&) {
                                                 on_odometry(m);
                                                 if (config.solve_in_receive_thread) solve_if_due();
                                               });
    ref_reader = std::make_unique<RefReader>(
        p, ctx.topic("reference"), dds::Qos::state(),
        [this](const trajectory_msgs::msg::MultiDOFJointTrajectory& m, const dds::SampleMeta&) { on_reference(m); });
    timing_reader = std::make_unique<TimingReader>(
        p, ctx.topic("relay/loop_timing"), dds::Qos::timing_feedback(),
        [this](const edgefly::msg::LoopTiming& m, const dds::SampleMeta&) {
          if (m.controller_id() != config.controller_id || !std::isfinite(m.rtt_ms()) || m.rtt_ms() < 0) return;
          std::lock_guard<std::mutex> lock(mutex);
          const double rtt_s = m.rtt_ms() * 1e-3;
          rtt_window_s[rtt_count++ % kRttWindow] = rtt_s;
          std::array<double, kRttWindow> sorted = rtt_window_s;
          const std::size_t n = std::min(rtt_count, kRttWindow);
          std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.begin() + n);
          rtt_feedback_s = sorted[n / 2];
        });
  }

  void on_odometry(const nav_msgs::msg::Odometry& m) {
    const TimeNs receive = now_wall_ns();
    OdometrySample s;
    std::lock_guard<std::mutex> lock(mutex);
    last_input_mono_ns = now_mono_ns();
    if (!convert::from_msg(m, s)) {
      ++rej_nonfinite;
      m_odom_rejected_nonfinite.inc();
      warn_log.warn(ctx.log(), "odometry rejected: non-finite field or non-unit quaternion");
      return;
    }
    // Finite but implausible (a rogue or broken publisher): solving from it would make a plan that is
    // within the input limits, so the relay could not tell it from a good one.
    if ((s.p_W.array().abs() > config.odom_max_position_m).any() || s.v_W.norm() > config.odom_max_speed_mps) {
      ++rej_range;
      m_odom_rejected_range.inc();
      warn_log.warn(ctx.log(), "odometry rejected: p_W ({:.1f}, {:.1f}, {:.1f}) m / |v_W| {:.1f} m/s outside "
                    "odom_max_position_m {} / odom_max_speed_mps {}", s.p_W.x(), s.p_W.y(), s.p_W.z(), s.v_W.norm(),
                    config.odom_max_position_m, config.odom_max_speed_mps);
      return;
    }
    // A stamp from the future would make every later genuine sample look out of order.
    if (config.max_odom_future_s > 0 && ns_to_s(s.stamp_ns - receive) > config.max_odom_future_s) {
      ++rej_range;
      m_odom_rejected_range.inc();
      warn_log.warn(ctx.log(), "odometry rejected: stamped {:.3f} s ahead of the edge clock (max_odom_future_s {:.3f})",
                    ns_to_s(s.stamp_ns - receive), config.max_odom_future_s);
      return;
    }
    if (s.stamp_ns <= last_odom_stamp_ns) {
      ++rej_order;
      m_odom_rejected_order.inc();
      warn_log.warn(ctx.log(), "odometry rejected: stamp {} not newer than the last accepted {}", s.stamp_ns,
                    last_odom_stamp_ns);
      return;
    }
    if (config.max_odom_age_s > 0 && ns_to_s(receive - s.stamp_ns) > config.max_odom_age_s) {
      ++rej_stale;
      m_odom_rejected_stale.inc();
      warn_log.warn(ctx.log(), "odometry rejected: {:.3f} s old (max_odom_age_s {:.3f})", ns_to_s(receive - s.stamp_ns),
                    config.max_odom_age_s);
      return;
    }
    last_odom_stamp_ns = s.stamp_ns;
    odom = s;
    odom_receive_ns = receive;
    odom_new = true;
    cv.notify_one();
  }

  void on_reference(const trajectory_msgs::msg::MultiDOFJointTrajectory& m) {
    const bool ok = convert::from_msg(m, ref_in);  // listener thread only: scratch reused
    std::lock_guard<std::mutex> lock(mutex);
    if (!ok) {
      ++ref_rejected;
      m_ref_rejected.inc();
      warn_log.warn(ctx.log(), "reference rejected: empty, non-finite or unevenly spaced");
      return;
    }
    std::swap(ref, ref_in);
    have_ref = true;
  }

  metrics::Health health() {
    std::lock_guard<std::mutex> lock(mutex);
    const TimeNs now = now_mono_ns();
    // Unhealthy only when it could solve (odometry recent and a reference present) but does not.
    const bool inputs = have_ref && last_input_mono_ns != 0 && ns_to_s(now - last_input_mono_ns) < config.health_timeout_s;
    if (inputs && ns_to_s(now - last_solve_mono_ns) > config.health_timeout_s)
      return {false, "odometry arrives but no solve for " + std::to_string(ns_to_s(now - last_solve_mono_ns)) + " s"};
    return {true, inputs ? "solving" : "waiting for odometry/reference"};
  }

  void publish(const Result& r, const SolveStamps& stamps) {
    fill_command(r, ++seq, stamps, cmd_msg);
    const TimeNs send = now_wall_ns();
    set_send_stamp(send, cmd_msg);
    cmd_writer->write(cmd_msg);
    InputRejections rejected;
    {
      std::lock_guard<std::mutex> lock(mutex);
      rejected = {rej_nonfinite, rej_stale, rej_order, ref_rejected};
    }
    // Every K-th solve, and at once when something is wrong: a solve that is not OK, or an input
    // rejected since the last diagnostics sample (the counters are cumulative, so nothing is lost).
    const bool news = r.status != Status::kOk || rejected.odom_nonfinite != diag_msg.odom_rejected_nonfinite() ||
                      rejected.odom_stale != diag_msg.odom_rejected_stale() ||
                      rejected.odom_order != diag_msg.odom_rejected_order() ||
                      rejected.reference != diag_msg.ref_rejected();
    if (!news && solves % static_cast<std::uint64_t>(config.diagnostics_every) != 0) return;
    fill_diagnostics(r, seq, send, config.mpc.horizon_steps, solves, failures, rejected, diag_msg);
    diag_writer->write(diag_msg);
  }

  // One solve from the newest inputs, when an odometry sample is new and due under the rate limit.
  // Called on one thread only: the DDS receive thread (solve_in_receive_thread) or the node's own.
  void solve_if_due() {
    OdometrySample x;
    TimeNs receive = 0;
    double rtt = NAN;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!odom_new || !have_ref) return;
      odom_new = false;
      // Rate limit on the odometry stamps (the robot's sample clock), not on when samples arrive or
      // when the last solve ended: transport jitter then never halves the rate of a 100 Hz stream
      // (which, with hot standby, would also miss the command DEADLINE and flap the ownership).
      if (last_solved_stamp_ns != 0 && odom.stamp_ns - last_solved_stamp_ns < min_period_ns) return;  // skip it
      last_solved_stamp_ns = odom.stamp_ns;
      x = odom;
      receive = odom_receive_ns;
      work_ref = ref;  // copy assignment keeps work_ref's storage: the listener may swap ref while we solve
      rtt = rtt_feedback_s;
    }
    if (!announced) {
      ctx.log().info("inputs arrived: solving at up to {:.0f} Hz ({})", config.rate_hz,
                     config.solve_in_receive_thread ? "in the DDS receive thread" : "on the node's thread");
      announced = true;
    }
    double delay = NAN;
    if (config.delay_source == "fixed") delay = config.fixed_delay_s;
    else if (config.delay_source == "feedback") delay = rtt;  // NaN until the relay reports: controller uses odom age
    const TimeNs solve_start = now_wall_ns();
    const Result& res = controller.step(x, work_ref, solve_start, delay);
    const TimeNs solve_end = now_wall_ns();
    {
      std::lock_guard<std::mutex> lock(mutex);  // health() reads it from the HTTP thread
      last_solve_mono_ns = now_mono_ns();
    }
    ++solves;
    m_solves.inc();
    m_solve_us.observe(res.solve_time_us);
    m_delay_s.set(res.delay_compensation_s);
    if (res.status == Status::kSafePlan) {
      ++failures;
      m_safe_plans.inc();
      warn_log.warn(ctx.log(), "solver: safe plan published ({})", res.safe_plan_reason);
    }
    publish(res, SolveStamps{x.stamp_ns, receive, solve_start, solve_end});
  }

  void run() {
    ctx.serve_http([this] { return health(); });
    ctx.log().info("{} ({} backend, N = {}, dt = {} s, delay compensation {}); waiting for {} and {} ...",
                   config.controller_id, config.mpc.solver, config.mpc.horizon_steps, config.mpc.dt_s,
                   config.mpc.delay_compensation ? config.delay_source : "off", ctx.topic("odometry"),
                   ctx.topic("reference"));
    if (config.solve_in_receive_thread) {
      while (!ctx.sleep_or_shutdown(std::chrono::milliseconds(100))) {
      }
      return;
    }
    while (!ctx.shutdown_requested()) {
      {
        std::unique_lock<std::mutex> lock(mutex);
        if (!cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return odom_new && have_ref; })) continue;
      }
      solve_if_due();
    }
  }
};

MpcNode::MpcNode(app::Context& ctx, const NodeConfig& config) : impl_(std::make_unique<Impl>(ctx, config)) {}
MpcNode::~MpcNode() = default;
void MpcNode::run() { impl_->run(); }

}  // namespace edgefly::mpc
