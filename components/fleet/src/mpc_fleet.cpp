// The multi-vehicle edge MPC (see mpc_fleet.hpp).
#include "mpc_fleet.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"
#include "edgefly/mpc/convert.hpp"
#include "edgefly/fleet/ready_queue.hpp"
#include "edgefly/fleet/rtt_filter.hpp"
#include "edgefly/recorder/stats.hpp"
#include "edgefly/recorder/summary_json.hpp"

#include <edgefly/msg/LoopTimingPubSubTypes.h>
#include <edgefly/msg/MpcCommandPubSubTypes.h>
#include <edgefly/msg/MpcDiagnosticsPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectoryPubSubTypes.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <cmath>
#include <fstream>
#include <mutex>
#include <thread>

namespace edgefly::fleet {

void MpcFleetConfig::bind(params::Table& t) {
  fleet::bind(t, fleet, false);
  fleet::bind(t, sched);
  mpc::bind(t, mpc);
  t.add("workers", &workers, "solver threads: 0 = one dedicated thread per vehicle; W = a pool of W threads "
                             "serving vehicles earliest deadline first", 0, 1024);
  t.add("controller_id", &controller_id, "replica name carried in every command (the same for every vehicle)");
  t.add("rate_hz", &rate_hz,
        "maximum solve rate per vehicle, on odometry stamps (each solve is due 1 / rate_hz after the last, +- half a "
        "period; earlier samples are skipped); solves are triggered by odometry arrival", 1.0, 1000.0);
  t.add("max_odom_age_s", &max_odom_age_s,
        "odometry older than this on the edge clock is stale and rejected (0 = off; needs synchronised clocks)", 0.0, 10.0);
  t.add("delay_source", &delay_source,
        "delay compensation horizon: feedback (the relay's measured RTT), odom_age (one clock), fixed",
        {"feedback", "odom_age", "fixed"});
  t.add("fixed_delay_s", &fixed_delay_s, "delay used with delay_source fixed", 0.0, 1.0);
  t.add("diagnostics", &diagnostics, "publish rt/<ns>/mpc/diagnostics for every solve");
  t.add("health_timeout_s", &health_timeout_s, "/healthz fails if a vehicle's odometry arrives but it was not solved for this long", 0.05, 60.0);
  t.add("stats.warmup_s", &stats_warmup_s, "statistics skip this long after each vehicle's first solve", 0.0, 3600.0);
  t.add("output_json", &output_json, "write per-vehicle solve statistics (JSON) here at exit; empty = none");
}

namespace {
using OdomReader = dds::Reader<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>;
using RefReader = dds::Reader<trajectory_msgs::msg::MultiDOFJointTrajectory,
                              trajectory_msgs::msg::MultiDOFJointTrajectoryPubSubType>;
using TimingReader = dds::Reader<edgefly::msg::LoopTiming, edgefly::msg::LoopTimingPubSubType>;
using CommandWriter = dds::Writer<edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType>;
using DiagWriter = dds::Writer<edgefly::msg::MpcDiagnostics, edgefly::msg::MpcDiagnosticsPubSubType>;

/// A series bounded at construction: samples beyond the capacity are counted, not stored.
struct Series {
  std::vector<double> v;
  std::uint64_t dropped = 0;
  explicit Series(std::size_t cap) { v.reserve(cap); }
  void add(double x) {
    if (v.size() < v.capacity()) v.push_back(x);
    else ++dropped;
  }
};

nlohmann::json stats_json(const Series& s) { return recorder::stats_json(recorder::summarize(s.v)); }

// Solves per MpcCommand.status, by name.
nlohmann::json status_json(const std::array<std::uint64_t, 3>& counts) {
  nlohmann::json j;
  for (std::uint8_t k = 0; k < counts.size(); ++k) j[command_status_name(k)] = counts[k];
  return j;
}
}  // namespace

struct MpcFleet::Impl {
  struct Slot {
    VehicleSlot where;
    int id = 0;
    mpc::Controller controller;
    ReadyQueue* queue = nullptr;  // the pool's, or this vehicle's own

    // inputs (DDS listener threads) under mutex
    std::mutex mutex;
    OdometrySample odom;
    TimeNs odom_receive_ns = 0;
    bool odom_new = false;
    bool scheduled = false;       // in a queue or being solved
    TimeNs last_odom_stamp_ns = 0;
    ReferencePreview ref, ref_in;  // ref_in: the listener's scratch (no allocation per message)
    bool have_ref = false;
    RttFilter rtt_filter;          // relay-measured RTTs -> delay to compensate (median)
    TimeNs last_input_mono_ns = 0;
    std::uint64_t rej_nonfinite = 0, rej_stale = 0, rej_order = 0, ref_rejected = 0;

    // worker side (one worker at a time per slot)
    ReferencePreview work_ref;
    TimeNs last_solve_mono_ns = 0;
    TimeNs next_due_ns = 0;       // odometry stamp the next solve is due at (rate limit)
    std::atomic<TimeNs> last_solve_mono_atomic{0};
    TimeNs first_solve_mono_ns = 0;
    std::uint64_t solves = 0, failures = 0, skipped_rate = 0, seq = 0;
    std::array<std::uint64_t, 3> status_counts{};
    Series solve_us, exec_ms, queue_ms;
    edgefly::msg::MpcCommand cmd_msg;
    edgefly::msg::MpcDiagnostics diag_msg;

    metrics::Counter* m_solves = nullptr;
    metrics::Counter* m_safe = nullptr;
    metrics::Counter* m_rejected = nullptr;
    metrics::Histogram* m_solve_us = nullptr;
    metrics::Histogram* m_exec_ms = nullptr;

    std::unique_ptr<CommandWriter> cmd_writer;
    std::unique_ptr<DiagWriter> diag_writer;
    std::unique_ptr<OdomReader> odom_reader;
    std::unique_ptr<RefReader> ref_reader;
    std::unique_ptr<TimingReader> timing_reader;

    Slot(const VehicleSlot& w, int i, const mpc::Params& p, std::size_t cap)
        : where(w), id(i), controller(p), solve_us(cap), exec_ms(cap), queue_ms(cap) {}
  };

  app::Context& ctx;
  MpcFleetConfig config;
  metrics::Registry registry{{{"component", "mpc_fleet"}}};
  std::unique_ptr<metrics::HttpEndpoint> http;
  std::vector<std::unique_ptr<Slot>> slots;
  std::vector<std::unique_ptr<ReadyQueue>> queues;  // one (pool) or one per vehicle
  const std::uint64_t host = host_id();
  TimeNs period_ns;
  app::RateLimitedLog warn_log{1.0};
  std::mutex log_mutex;  // RateLimitedLog is not thread-safe
  std::vector<double> worker_cpu_s;

  Impl(app::Context& c, const MpcFleetConfig& cfg) : ctx(c), config(cfg) {
    period_ns = static_cast<TimeNs>(std::llround(1e9 / config.rate_hz));
    const auto where = layout(config.fleet);
    const double expect_s = ctx.options().duration_s > 0 ? ctx.options().duration_s + 30.0 : 600.0;
    const auto cap = static_cast<std::size_t>(std::min(expect_s * config.rate_hz, 360000.0));
    const bool pool = config.workers > 0;
    if (pool) queues.push_back(std::make_unique<ReadyQueue>(where.size()));
    for (std::size_t i = 0; i < where.size(); ++i) {
      auto s = std::make_unique<Slot>(where[i], static_cast<int>(i), config.mpc, cap);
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
      const std::string label = "vehicle=\"" + ns + "\"";
      s.m_solves = &registry.counter("edgefly_mpc_solves_total", "solves", label);
      s.m_safe = &registry.counter("edgefly_mpc_safe_plans_total", "solves that published the hover safe plan", label);
      s.m_rejected = &registry.counter("edgefly_mpc_odom_rejected_total", "odometry rejected (any reason)", label);
      s.m_solve_us = &registry.histogram("edgefly_mpc_solve_time_us", "solver wall time",
                                         {50, 100, 150, 200, 250, 300, 400, 500, 750, 1000, 2000, 5000, 10000}, label);
      s.m_exec_ms = &registry.histogram("edgefly_mpc_exec_ms", "odometry receive to command send (T_exec), queueing included",
                                        {0.25, 0.5, 1, 2, 3, 5, 7.5, 10, 20, 50}, label);
      s.cmd_msg.plan().reserve(static_cast<std::size_t>(mpc::kMaxHorizonSteps));
      s.cmd_msg.controller_id(config.controller_id);
      s.cmd_msg.edge_host_id(host);
      s.cmd_msg.header().frame_id("world");
      s.diag_msg.controller_id(config.controller_id);
      s.diag_msg.backend(config.mpc.solver);
      s.work_ref.samples.reserve(1024);
      s.cmd_writer = std::make_unique<CommandWriter>(p, dds::topic_name(ns, "mpc/command"), dds::Qos::command());
      if (config.diagnostics)
        s.diag_writer = std::make_unique<DiagWriter>(p, dds::topic_name(ns, "mpc/diagnostics"), dds::Qos::stream(10));
      s.odom_reader = std::make_unique<OdomReader>(p, dds::topic_name(ns, "odometry"), dds::Qos::state(),
                                                   [this, &s](const nav_msgs::msg::Odometry& m, const dds::SampleMeta&) {
                                                     on_odometry(s, m);
                                                   });
      s.ref_reader = std::make_unique<RefReader>(
          p, dds::topic_name(ns, "reference"), dds::Qos::state(),
          [this, &s](const trajectory_msgs::msg::MultiDOFJointTrajectory& m, const dds::SampleMeta&) { on_reference(s, m); });
      s.timing_reader = std::make_unique<TimingReader>(
          p, dds::topic_name(ns, "relay/loop_timing"), dds::Qos::timing_feedback(),
          [this, &s](const edgefly::msg::LoopTiming& m, const dds::SampleMeta&) {
            if (m.controller_id() != config.controller_id || !std::isfinite(m.rtt_ms()) || m.rtt_ms() < 0) return;
            std::lock_guard<std::mutex> lock(s.mutex);
            s.rtt_filter.add(m.rtt_ms() * 1e-3);
          });
    }
  }

  void warn(const std::string& text) {
    std::lock_guard<std::mutex> lock(log_mutex);
    warn_log.warn(ctx.log(), "{}", text);
  }

  /// Queues the slot if it has work and is neither queued nor being solved. Caller holds s.mutex.
  void schedule_locked(Slot& s) {
    if (s.scheduled || !s.odom_new || !s.have_ref) return;
    s.scheduled = s.queue->push(s.id, s.odom.stamp_ns);
  }

  void on_odometry(Slot& s, const nav_msgs::msg::Odometry& m) {
    const TimeNs receive = now_wall_ns();
    OdometrySample o;
    const bool finite = convert::from_msg(m, o);
    std::lock_guard<std::mutex> lock(s.mutex);
    s.last_input_mono_ns = now_mono_ns();
    const char* why = nullptr;
    if (!finite) {
      why = "non-finite field or non-unit quaternion";
      ++s.rej_nonfinite;
    } else if (o.stamp_ns <= s.last_odom_stamp_ns) {
      why = "stamp not newer than the last accepted";
      ++s.rej_order;
    } else if (config.max_odom_age_s > 0 && ns_to_s(receive - o.stamp_ns) > config.max_odom_age_s) {
      why = "older than max_odom_age_s";
      ++s.rej_stale;
    }
    if (why) {
      s.m_rejected->inc();
      warn(s.where.ns + ": odometry rejected: " + why);
      return;
    }
    s.last_odom_stamp_ns = o.stamp_ns;
    s.odom = o;
    s.odom_receive_ns = receive;
    s.odom_new = true;
    schedule_locked(s);
  }

  void on_reference(Slot& s, const trajectory_msgs::msg::MultiDOFJointTrajectory& m) {
    const bool ok = convert::from_msg(m, s.ref_in);  // listener thread only: scratch reused
    std::lock_guard<std::mutex> lock(s.mutex);
    if (!ok) {
      ++s.ref_rejected;
      warn(s.where.ns + ": reference rejected: empty, non-finite or unevenly spaced");
      return;
    }
    std::swap(s.ref, s.ref_in);
    s.have_ref = true;
    schedule_locked(s);
  }

  void solve(Slot& s) {
    OdometrySample x;
    TimeNs receive = 0;
    double rtt = NAN;
    const TimeNs picked_wall = now_wall_ns();
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      x = s.odom;
      receive = s.odom_receive_ns;
      s.odom_new = false;
      s.work_ref = s.ref;  // copy assignment keeps work_ref's storage
      rtt = s.rtt_filter.estimate();  // NaN until enough samples: the controller uses the odometry age
    }
    // Rate limit on the robot's clock (odometry stamps), not on solve times, with half a period of
    // tolerance around each due time: a late tick or a queued solve must not make the next,
    // punctual sample look "too soon" (a dropped sample is a missed deadline), while odometry
    // faster than rate_hz is still thinned to rate_hz on average.
    const bool too_soon = s.next_due_ns != 0 && x.stamp_ns < s.next_due_ns - period_ns / 2;
    if (too_soon) {
      ++s.skipped_rate;
    } else {
      double delay = NAN;
      if (config.delay_source == "fixed") delay = config.fixed_delay_s;
      else if (config.delay_source == "feedback") delay = rtt;
      const TimeNs solve_start = now_wall_ns();
      const mpc::Result& res = s.controller.step(x, s.work_ref, solve_start, delay);
      const TimeNs solve_end = now_wall_ns();
      s.last_solve_mono_ns = now_mono_ns();
      s.next_due_ns = s.next_due_ns == 0 ? x.stamp_ns + period_ns : std::max(s.next_due_ns + period_ns, x.stamp_ns + period_ns / 2);
      s.last_solve_mono_atomic.store(s.last_solve_mono_ns);
      if (s.first_solve_mono_ns == 0) s.first_solve_mono_ns = s.last_solve_mono_ns;
      ++s.solves;
      ++s.status_counts[std::min<std::size_t>(static_cast<std::size_t>(res.status), 2)];
      s.m_solves->inc();
      s.m_solve_us->observe(res.solve_time_us);
      if (res.status == mpc::Status::kSafePlan) {
        ++s.failures;
        s.m_safe->inc();
        warn(s.where.ns + ": solver: safe plan published (" + res.safe_plan_reason + ")");
      }
      const TimeNs send = publish(s, res, mpc::SolveStamps{x.stamp_ns, receive, solve_start, solve_end});
      const double exec_ms = ns_to_s(send - receive) * 1e3;
      s.m_exec_ms->observe(exec_ms);
      if (ns_to_s(s.last_solve_mono_ns - s.first_solve_mono_ns) >= config.stats_warmup_s) {
        s.solve_us.add(res.solve_time_us);
        s.exec_ms.add(exec_ms);
        s.queue_ms.add(ns_to_s(picked_wall - receive) * 1e3);
      }
    }
    std::lock_guard<std::mutex> lock(s.mutex);
    s.scheduled = false;
    schedule_locked(s);  // odometry that arrived during the solve
  }

  TimeNs publish(Slot& s, const mpc::Result& r, const mpc::SolveStamps& stamps) {
    mpc::fill_command(r, ++s.seq, stamps, s.cmd_msg);
    const TimeNs send = now_wall_ns();
    mpc::set_send_stamp(send, s.cmd_msg);
    s.cmd_writer->write(s.cmd_msg);
    if (s.diag_writer) {
      mpc::InputRejections rejected;
      {
        std::lock_guard<std::mutex> lock(s.mutex);
        rejected = {s.rej_nonfinite, s.rej_stale, s.rej_order, s.ref_rejected};
      }
      mpc::fill_diagnostics(r, s.seq, send, config.mpc.horizon_steps, s.solves, s.failures, rejected, s.diag_msg);
      s.diag_writer->write(s.diag_msg);
    }
    return send;
  }

  metrics::Health health() {
    const TimeNs now = now_mono_ns();
    std::string stuck;
    int solving = 0;
    for (auto& sp : slots) {
      Slot& s = *sp;
      std::lock_guard<std::mutex> lock(s.mutex);
      const bool inputs = s.have_ref && s.last_input_mono_ns != 0 && ns_to_s(now - s.last_input_mono_ns) < config.health_timeout_s;
      if (!inputs) continue;
      if (ns_to_s(now - s.last_solve_mono_atomic.load()) > config.health_timeout_s) stuck += (stuck.empty() ? "" : ",") + s.where.ns;
      else ++solving;
    }
    if (!stuck.empty()) return {false, "inputs arrive but no solve for > health_timeout_s: " + stuck};
    return {true, std::to_string(solving) + "/" + std::to_string(slots.size()) + " vehicles solving"};
  }

  void worker(int k, ReadyQueue* queue, const std::vector<int>& cpus, bool* warned) {
    if (!cpus.empty()) {
      const std::string e = pin_current_thread({cpus[static_cast<std::size_t>(k) % cpus.size()]});
      if (!e.empty() && k == 0) ctx.log().warn("sched.worker_cpus: {} (running unpinned)", e);
    }
    if (const std::string e = apply_priority(config.sched); !e.empty() && !*warned) {
      *warned = true;  // benign race: at worst logged twice
      ctx.log().warn("sched.policy/priority/nice not applied: {} (running at normal priority)", e);
    }
    while (!ctx.shutdown_requested()) {
      const auto slot = queue->pop(std::chrono::milliseconds(100));
      if (slot) solve(*slots[static_cast<std::size_t>(*slot)]);
    }
    worker_cpu_s[static_cast<std::size_t>(k)] = thread_cpu_s();
  }

  void run() {
    // Placement first: threads created from here on (Fast DDS's included) inherit the mask.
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
    const int workers = config.workers > 0 ? config.workers : static_cast<int>(slots.size());
    ctx.log().info("{} vehicles ({} .. {}), {} backend N = {}, {} ({} threads{}{}); waiting for odometry and references ...",
                   slots.size(), slots.front()->where.ns, slots.back()->where.ns, config.mpc.solver,
                   config.mpc.horizon_steps, config.workers > 0 ? "EDF pool" : "one thread per vehicle", workers,
                   config.sched.worker_cpus.empty() ? "" : ", pinned to " + config.sched.worker_cpus,
                   config.sched.policy == "other" ? "" : ", " + config.sched.policy + " " + std::to_string(config.sched.priority));
    const auto cpus = parse_cpu_list(config.sched.worker_cpus);
    worker_cpu_s.assign(static_cast<std::size_t>(workers), 0.0);
    bool warned = false;
    std::vector<std::thread> threads;
    for (int k = 0; k < workers; ++k) {
      ReadyQueue* q = config.workers > 0 ? queues.front().get() : queues[static_cast<std::size_t>(k)].get();
      threads.emplace_back([this, k, q, &cpus, &warned] { worker(k, q, cpus, &warned); });
    }
    ctx.wait_for_shutdown();
    for (auto& q : queues) q->close();
    for (auto& t : threads) t.join();
    // Readers first: no listener may run into a slot while it is torn down.
    for (auto& s : slots) {
      s->odom_reader.reset();
      s->ref_reader.reset();
      s->timing_reader.reset();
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
    j["config"] = {{"solver", config.mpc.solver}, {"horizon_steps", config.mpc.horizon_steps}, {"rate_hz", config.rate_hz}};
    nlohmann::json vehicles = nlohmann::json::object();
    std::uint64_t total = 0;
    for (auto& sp : slots) {
      Slot& s = *sp;
      total += s.solves;
      vehicles[s.where.ns] = {{"solves", s.solves},
                              {"safe_plans", s.failures},
                              {"skipped_rate", s.skipped_rate},
                              {"status_counts", status_json(s.status_counts)},
                              {"odom_rejected", s.rej_nonfinite + s.rej_stale + s.rej_order},
                              {"solve_us", stats_json(s.solve_us)},
                              {"exec_ms", stats_json(s.exec_ms)},
                              {"queue_ms", stats_json(s.queue_ms)}};
      const auto ex = recorder::summarize(s.exec_ms.v);
      ctx.log().info("{}: {} solves ({} safe plans), T_exec median {:.2f} ms p99 {:.2f} ms", s.where.ns, s.solves,
                     s.failures, ex.median, ex.p99);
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

MpcFleet::MpcFleet(app::Context& ctx, const MpcFleetConfig& config) : impl_(std::make_unique<Impl>(ctx, config)) {}
MpcFleet::~MpcFleet() = default;
void MpcFleet::run() { impl_->run(); }

}  // namespace edgefly::fleet
