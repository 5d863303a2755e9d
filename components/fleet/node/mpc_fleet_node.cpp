// The multi-vehicle edge MPC (see mpc_fleet_node.hpp).
#include "mpc_fleet_node.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/mpc/mpc_endpoints.hpp"
#include "edgefly/fleet/ready_queue.hpp"
#include "edgefly/fleet/series.hpp"
#include "edgefly/mpc/mpc_cycle.hpp"
#include "edgefly/common/stats.hpp"
#include "edgefly/common/stats_json.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <fstream>
#include <mutex>
#include <thread>

namespace edgefly::fleet {

void MpcFleetConfig::bind(params::Table& t) {
  fleet::bind(t, fleet, false);
  fleet::bind(t, sched);
  mpc::bind(t, mpc);
  mpc::bind(t, gate);
  t.add("workers", &workers, "solver threads: 0 = one dedicated thread per vehicle; W = a pool of W threads "
                             "serving vehicles earliest deadline first", 0, 1024);
  t.add("controller_id", &controller_id, "replica name carried in every command (the same for every vehicle)");
  t.add("diagnostics", &diagnostics, "publish rt/<ns>/mpc/diagnostics for every solve");
  t.add("health_timeout_s", &health_timeout_s, "/healthz fails if a vehicle's odometry arrives but it was not solved for this long", 0.05, 60.0);
  t.add("stats.warmup_s", &stats_warmup_s, "statistics skip this long after each vehicle's first solve", 0.0, 3600.0);
  t.add("output_json", &output_json, "write per-vehicle solve statistics (JSON) here at exit; empty = none");
}

namespace {

// Solves per MpcCommand.status, by name.
nlohmann::json status_json(const std::array<std::uint64_t, 3>& counts) {
  nlohmann::json j;
  for (std::uint8_t k = 0; k < counts.size(); ++k) j[command_status_name(k)] = counts[k];
  return j;
}
}  // namespace

struct MpcFleetNode::Impl {
  struct Slot {
    VehicleSlot where;
    int id = 0;
    mpc::MpcCycle cycle;          // edgefly-mpc's per-cycle path: gate, controller, messages
    ReadyQueue* queue = nullptr;  // the pool's, or this vehicle's own

    std::mutex mutex;             // the cycle's input side (DDS listener threads) vs take()
    bool scheduled = false;       // in a queue or being solved

    // worker side (one worker at a time per slot)
    TimeNs first_solve_mono_ns = 0;
    std::array<std::uint64_t, 3> status_counts{};
    Series solve_us, exec_ms, queue_ms;

    mpc::MpcEndpoints io;

    Slot(const VehicleSlot& w, int i, const MpcFleetConfig& c, metrics::Registry& registry, std::size_t cap)
        : where(w),
          id(i),
          cycle(c.mpc, c.gate, mpc::CycleOptions{c.controller_id, host_id(), c.diagnostics ? 1 : 0}, registry,
                "vehicle=\"" + w.ns + "\""),
          solve_us(cap),
          exec_ms(cap),
          queue_ms(cap) {}
  };

  app::Context& ctx;
  MpcFleetConfig config;
  std::vector<std::unique_ptr<Slot>> slots;
  std::vector<std::unique_ptr<ReadyQueue>> queues;  // one (pool) or one per vehicle
  app::RateLimitedLog warn_log{1.0};
  std::mutex log_mutex;  // RateLimitedLog is not thread-safe
  std::vector<double> worker_cpu_s;

  Impl(app::Context& c, const MpcFleetConfig& cfg) : ctx(c), config(cfg) {
    const auto where = layout(config.fleet);
    const double expect_s = ctx.options().duration_s > 0 ? ctx.options().duration_s + 30.0 : 600.0;
    const auto cap = static_cast<std::size_t>(std::min(expect_s * config.gate.rate_hz, 360000.0));
    const bool pool = config.workers > 0;
    if (pool) queues.push_back(std::make_unique<ReadyQueue>(where.size()));
    for (std::size_t i = 0; i < where.size(); ++i) {
      auto s = std::make_unique<Slot>(where[i], static_cast<int>(i), config, ctx.metrics(), cap);
      if (!pool) queues.push_back(std::make_unique<ReadyQueue>(1));
      s->queue = pool ? queues.front().get() : queues.back().get();
      slots.push_back(std::move(s));
    }
  }

  void create_endpoints() {
    auto& p = ctx.participant();
    for (auto& sp : slots) {
      Slot& s = *sp;
      const std::string& ns = s.where.ns;
      s.io.cmd_writer = std::make_unique<dds::MpcCommandWriter>(p, dds::topic_name(ns, "mpc/command"), dds::Qos::command());
      if (config.diagnostics)
        s.io.diag_writer =
            std::make_unique<dds::MpcDiagnosticsWriter>(p, dds::topic_name(ns, "mpc/diagnostics"), dds::Qos::stream(10));
      s.io.odom_reader = std::make_unique<dds::OdometryReader>(
          p, dds::topic_name(ns, "odometry"), dds::Qos::state(),
          [this, &s](const nav_msgs::msg::Odometry& m, const dds::SampleMeta&) { on_odometry(s, m); });
      s.io.ref_reader = std::make_unique<dds::ReferenceReader>(
          p, dds::topic_name(ns, "reference"), dds::Qos::state(),
          [this, &s](const trajectory_msgs::msg::MultiDOFJointTrajectory& m, const dds::SampleMeta&) { on_reference(s, m); });
      s.io.timing_reader = std::make_unique<dds::LoopTimingReader>(
          p, dds::topic_name(ns, "relay/loop_timing"), dds::Qos::timing_feedback(),
          [&s](const edgefly::msg::LoopTiming& m, const dds::SampleMeta&) {
            std::lock_guard<std::mutex> lock(s.mutex);
            s.cycle.on_loop_timing(m);
          });
      if (auto why = s.io.read_relay_status(p, dds::topic_name(ns, "relay/status"),
                                            [&s](const edgefly::msg::RelayStatus& m, const dds::SampleMeta&) {
                                              std::lock_guard<std::mutex> lock(s.mutex);
                                              s.cycle.on_relay_status(m);  // a refusal is counted in /metrics
                                            }))
        warn(*why);
    }
  }

  void warn(const std::string& text) {
    std::lock_guard<std::mutex> lock(log_mutex);
    warn_log.warn(ctx.log(), "{}", text);
  }

  /// Queues the slot if it has work and is neither queued nor being solved. Caller holds s.mutex.
  void schedule_locked(Slot& s) {
    if (s.scheduled || !s.cycle.ready()) return;
    s.scheduled = s.queue->push(s.id, s.cycle.newest_stamp_ns());
  }

  void on_odometry(Slot& s, const nav_msgs::msg::Odometry& m) {
    const TimeNs receive = now_wall_ns();
    std::lock_guard<std::mutex> lock(s.mutex);
    if (s.cycle.on_odometry(m, receive)) {
      warn(s.where.ns + ": odometry rejected: " + s.cycle.describe_rejection());
      return;
    }
    if (const std::string n = s.cycle.take_reanchor_notice(); !n.empty()) warn(s.where.ns + ": " + n);
    schedule_locked(s);
  }

  void on_reference(Slot& s, const trajectory_msgs::msg::MultiDOFJointTrajectory& m) {
    const bool ok = s.cycle.convert_reference(m);  // listener thread only: scratch reused
    std::lock_guard<std::mutex> lock(s.mutex);
    s.cycle.commit_reference(ok);
    if (!ok) {
      warn(s.where.ns + ": reference rejected: empty, non-finite or unevenly spaced");
      return;
    }
    schedule_locked(s);
  }

  void solve(Slot& s) {
    const TimeNs picked_wall = now_wall_ns();
    bool due = false;
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      due = s.cycle.take();  // the rate limit may skip the sample (counted)
    }
    if (due) {
      const mpc::SolveOutcome& out = s.cycle.solve();
      s.io.cmd_writer->write(s.cycle.command_msg());
      if (out.diagnostics && s.io.diag_writer) s.io.diag_writer->write(s.cycle.diagnostics_msg());
      const mpc::Result& res = *out.result;
      const TimeNs solved_mono = now_mono_ns();
      if (s.first_solve_mono_ns == 0) s.first_solve_mono_ns = solved_mono;
      ++s.status_counts[std::min<std::size_t>(static_cast<std::size_t>(res.status), 2)];
      if (res.status == mpc::Status::kSafePlan) warn(s.where.ns + ": solver: safe plan published (" + res.safe_plan_reason + ")");
      if (ns_to_s(solved_mono - s.first_solve_mono_ns) >= config.stats_warmup_s) {
        s.solve_us.add(res.solve_time_us);
        s.exec_ms.add(ns_to_s(out.send_ns - out.stamps.receive) * 1e3);
        s.queue_ms.add(ns_to_s(picked_wall - out.stamps.receive) * 1e3);
      }
    }
    std::lock_guard<std::mutex> lock(s.mutex);
    s.scheduled = false;
    schedule_locked(s);  // odometry that arrived during the solve
  }

  metrics::Health health() {
    const TimeNs now = now_mono_ns();
    std::string stuck;
    int solving = 0;
    for (auto& sp : slots) {
      Slot& s = *sp;
      std::lock_guard<std::mutex> lock(s.mutex);
      const auto h = s.cycle.health(now, config.health_timeout_s);
      if (h == mpc::MpcCycle::Health::kStuck) stuck += (stuck.empty() ? "" : ",") + s.where.ns;
      else if (h == mpc::MpcCycle::Health::kSolving) ++solving;
    }
    if (!stuck.empty()) return {false, "inputs arrive but no solve for > health_timeout_s: " + stuck};
    return {true, std::to_string(solving) + "/" + std::to_string(slots.size()) + " vehicles solving"};
  }

  void worker(int k, ReadyQueue* queue, const std::vector<int>& cpus) {
    const std::vector<int> mine = cpus.empty() ? std::vector<int>{} : std::vector<int>{cpus[static_cast<std::size_t>(k) % cpus.size()]};
    const auto warnings = place_thread(config.sched, mine);
    if (k == 0)  // every worker gets the same answer: say it once
      for (const std::string& w : warnings) ctx.log().warn("{}", w);
    while (!ctx.shutdown_requested()) {
      const auto slot = queue->pop(std::chrono::milliseconds(100));
      if (slot) solve(*slots[static_cast<std::size_t>(*slot)]);
    }
    worker_cpu_s[static_cast<std::size_t>(k)] = thread_cpu_s();
  }

  void run() {
    // Placement first: threads created from here on (Fast DDS's included) inherit the mask.
    for (const std::string& w : place_process(config.sched)) ctx.log().warn("{}", w);
    create_endpoints();
    ctx.serve_http([this] { return health(); });
    const int workers = config.workers > 0 ? config.workers : static_cast<int>(slots.size());
    ctx.log().info("{} vehicles ({} .. {}), {} backend N = {}, {} ({} threads{}{}); waiting for odometry and references ...",
                   slots.size(), slots.front()->where.ns, slots.back()->where.ns, config.mpc.solver,
                   config.mpc.horizon_steps, config.workers > 0 ? "EDF pool" : "one thread per vehicle", workers,
                   config.sched.worker_cpus.empty() ? "" : ", pinned to " + config.sched.worker_cpus,
                   config.sched.policy == "other" ? "" : ", " + config.sched.policy + " " + std::to_string(config.sched.priority));
    const auto cpus = parse_cpu_list(config.sched.worker_cpus);
    worker_cpu_s.assign(static_cast<std::size_t>(workers), 0.0);
    std::vector<std::thread> threads;
    for (int k = 0; k < workers; ++k) {
      ReadyQueue* q = config.workers > 0 ? queues.front().get() : queues[static_cast<std::size_t>(k)].get();
      threads.emplace_back([this, k, q, &cpus] { worker(k, q, cpus); });
    }
    ctx.wait_for_shutdown();
    for (auto& q : queues) q->close();
    for (auto& t : threads) t.join();
    // Readers first: no listener may run into a slot while it is torn down.
    for (auto& s : slots) {
      s->io.reset_readers();
    }
    report();
  }

  void report() {
    nlohmann::json j;
    double user_s = 0, sys_s = 0;
    process_cpu_s(&user_s, &sys_s);
    j["process"] = {{"executable", "edgefly-mpc-fleet"}, {"wall_s", ctx.elapsed_s()}, {"cpu_user_s", user_s},
                    {"cpu_system_s", sys_s}, {"cpu_pct", 100.0 * (user_s + sys_s) / std::max(1e-9, ctx.elapsed_s())},
                    {"workers", worker_cpu_s.size()}, {"worker_cpu_s", worker_cpu_s},
                    {"mode", config.workers > 0 ? "pool" : "thread_per_vehicle"},
                    {"worker_cpus", config.sched.worker_cpus}, {"process_cpus", config.sched.process_cpus},
                    {"policy", config.sched.policy}, {"priority", config.sched.priority}};
    j["config"] = {{"solver", config.mpc.solver}, {"horizon_steps", config.mpc.horizon_steps}, {"rate_hz", config.gate.rate_hz}};
    nlohmann::json vehicles = nlohmann::json::object();
    std::uint64_t total = 0;
    for (auto& sp : slots) {
      Slot& s = *sp;
      const auto& gate = s.cycle.gate();
      total += s.cycle.solves();
      vehicles[s.where.ns] = {{"solves", s.cycle.solves()},
                              {"safe_plans", s.cycle.safe_plans()},
                              {"skipped_rate", gate.skipped_rate()},
                              {"relay_feedback", {{"taken", s.cycle.feedback_taken()},
                                                  {"refused", s.cycle.feedback_refused()},
                                                  {"solves_with", s.cycle.controller().steps_with_feedback()},
                                                  {"solves_without", s.cycle.controller().steps_without_feedback()}}},
                              {"status_counts", status_json(s.status_counts)},
                              {"odom_rejected", gate.rejected().total()},
                              {"odom_rejected_by_reason", {{"nonfinite", gate.rejected().nonfinite},
                                                           {"range", gate.rejected().range},
                                                           {"future", gate.rejected().future},
                                                           {"order", gate.rejected().order},
                                                           {"stale", gate.rejected().stale}}},
                              {"solve_us", stats::summary_json(s.solve_us.v)},
                              {"exec_ms", stats::summary_json(s.exec_ms.v)},
                              {"queue_ms", stats::summary_json(s.queue_ms.v)}};
      const auto ex = stats::summarize(s.exec_ms.v);
      ctx.log().info("{}: {} solves ({} safe plans), T_exec median {:.2f} ms p99 {:.2f} ms", s.where.ns,
                     s.cycle.solves(), s.cycle.safe_plans(), ex.median, ex.p99);
    }
    j["vehicles"] = vehicles;
    j["total_solves"] = total;
    if (!config.output_json.empty()) {
      std::ofstream out(config.output_json);
      if (!out) throw std::runtime_error("output_json: cannot write " + config.output_json);
      out << j.dump(2) << "\n";
      ctx.log().info("wrote {}", config.output_json);
    }
  }
};

MpcFleetNode::MpcFleetNode(app::Context& ctx, const MpcFleetConfig& config) : impl_(std::make_unique<Impl>(ctx, config)) {}
MpcFleetNode::~MpcFleetNode() = default;
void MpcFleetNode::run() { impl_->run(); }

}  // namespace edgefly::fleet
