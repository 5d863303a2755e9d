#include "recorder_node.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"
#include "edgefly/common/vehicle_topics.hpp"
#include "edgefly/recorder/cpu.hpp"
#include "edgefly/common/stats.hpp"
#include "edgefly/recorder/summary.hpp"
#include "edgefly/common/stats_json.hpp"

#include <edgefly/msg/LoopTimingPubSubTypes.h>
#include <edgefly/msg/MpcCommandPubSubTypes.h>
#include <edgefly/msg/MpcDiagnosticsPubSubTypes.h>
#include <edgefly/msg/RelayStatusPubSubTypes.h>
#include <mav_msgs/msg/RollPitchYawrateThrustPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectoryPubSubTypes.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

namespace edgefly::recorder {

void RecorderConfig::bind(params::Table& t) {
  t.add("output_dir", &output_dir, "run folder to write (created)");
  t.add("progress_period_s", &progress_period_s, "seconds between progress lines (0 = none)", 0.0, 3600.0);
  t.add("settle_s", &settle_s, "tracking statistics 'after ramp' start this long after the first reference", 0.0, 3600.0);
  t.add("cpu.rate_hz", &cpu_rate_hz, "CPU sampling rate", 0.1, 50.0);
  t.add("cpu.processes", &cpu_processes, "comma-separated process names to sample CPU of (per process)");
  t.add("cpu.cgroups", &cpu_cgroups, "comma-separated name=cgroup-folder pairs to sample CPU of (containers)");
  t.add("wait_for_data_s", &wait_for_data_s, "fail if no odometry arrives within this many seconds", 1.0, 3600.0);
  t.add("exclusive_ownership", &exclusive_ownership,
        "read mpc/command with EXCLUSIVE ownership, as the relay does under hot standby (then command.csv holds the "
        "played replica's commands; a SHARED reader matches no EXCLUSIVE writer)");
  t.add("command_deadline_s", &command_deadline_s,
        "with exclusive_ownership: DEADLINE of the command reader, as the relay's command_deadline_s. Without one "
        "ownership never passes on: after the primary dies the recording would hold no more commands",
        0.005, 1.0);
  t.add("odometry_topic", &odometry_topic,
        "the odometry odometry.csv holds and the tracking error is scored on: odometry (what the controllers see), "
        "or ground_truth/odometry (the simulator's exact state, published beside a noisy estimate)");
  mcap.bind(t);
}

namespace {

const char* relay_state_name(int s) {
  return (s >= 0 && s < 256) ? wire::relay_state_name(static_cast<std::uint8_t>(s)) : "UNKNOWN";  // the IDL's names
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, sep);)
    if (!item.empty()) out.push_back(item);
  return out;
}

/// A CSV file written as samples arrive (each line complete, so a killed run still leaves data).
class Csv {
 public:
  // 12 significant digits: an hour's clock offset in ms (-3600000.123) keeps its microseconds.
  Csv(const std::filesystem::path& path, const std::string& header) : out_(path) {
    out_.precision(12);
    out_ << header << "\n";
  }
  template <class... T>
  void row(const T&... v) {
    std::lock_guard<std::mutex> lock(mutex_);
    bool first = true;
    ((out_ << (first ? "" : ",") << v, first = false), ...);
    out_ << "\n";
  }
  void flush() {
    std::lock_guard<std::mutex> lock(mutex_);
    out_.flush();
  }

 private:
  std::ofstream out_;
  std::mutex mutex_;
};

}  // namespace

struct RecorderNode::Impl {
  app::Context& ctx;
  RecorderConfig config;
  std::filesystem::path dir;
  TimeNs t0_wall = now_wall_ns();

  std::unique_ptr<Csv> odom_csv, ref_csv, cmd_csv, timing_csv, status_csv, diag_csv, att_csv, cpu_csv;

  std::mutex mutex;
  std::vector<std::pair<TimeNs, Eigen::Vector3d>> odom;  // stamp, position
  std::map<TimeNs, Eigen::Vector3d> ref;                 // newest preview value per time
  TimeNs first_ref_ns = 0;
  std::vector<double> rtt, ttre, exec, tter, solve;
  std::uint64_t split_exact = 0, split_estimated = 0;  // loop-timing samples by offset_exact
  std::vector<TimeNs> timing_arrivals;
  std::set<std::pair<std::string, std::uint64_t>> commands_seen, timed_commands;
  std::map<std::string, std::uint64_t> status_counts;
  std::vector<double> iterations;
  std::map<std::string, std::pair<std::uint64_t, std::uint64_t>> solve_span;  // controller -> first, last solves
  std::set<std::string> states_visited;
  static constexpr double kNoStatusWarnS = 5.0;
  bool warned_no_status = false;
  bool warned_no_ref = false;
  std::vector<std::string> state_sequence;
  std::set<std::string> controllers;
  edgefly::msg::RelayStatus last_status;
  bool have_status = false;
  std::atomic<std::uint64_t> odom_count{0};
  double last_err = NAN;
  std::atomic<std::uint64_t> undecodable{0};
  app::RateLimitedLog undecodable_log{5.0};

  // Every reader takes the serialized bytes (raw), records them in flight.mcap, then decodes them
  // with the generated type for the CSVs: one reader per topic, no re-encoding. Declared before
  // the readers, so it outlives their callbacks.
  std::unique_ptr<McapRecording> mcap;
  std::unique_ptr<dds::RawReader> odom_reader, ref_reader, cmd_reader, timing_reader, status_reader, diag_reader,
      att_reader, setpoint_reader;

  // CPU sampling
  struct CpuSource {
    std::string name;
    std::string kind;  // process | cgroup | host
    std::string cgroup;
    CpuRate rate;
    std::vector<double> us, sy;
    double rss_max_mib = 0.0;  // processes: the largest resident set seen (summed over same-named processes)
  };
  std::vector<CpuSource> cpu_sources;
  std::thread cpu_thread;
  std::atomic<bool> stop{false};

  double rel_s(TimeNs t) const { return ns_to_s(t - t0_wall); }

  /// A raw reader of vehicle topic `name`: records each sample, decodes it, then calls on_msg.
  template <class Msg, class PubSubType, class F>
  std::unique_ptr<dds::RawReader> subscribe(const std::string& name, const dds::Qos& qos, F on_msg) {
    const auto& topic = topics::vehicle_topic(name);
    const int channel = mcap->add(topic, ctx.topic(name));
    auto decoder = std::make_shared<dds::Decoder<Msg, PubSubType>>(topic.type);
    return std::make_unique<dds::RawReader>(
        ctx.participant(), ctx.topic(name), topic.type, qos,
        [this, name, channel, decoder, on_msg](dds::SerializedSample& s, const dds::SampleMeta& meta) {
          if (!mcap->record(channel, s, meta)) return;  // recording closed: in neither file
          const Msg* m = decoder->decode(s);
          if (m == nullptr) {  // in flight.mcap as received, not in the CSV
            undecodable.fetch_add(1);
            std::lock_guard<std::mutex> lock(mutex);
            undecodable_log.warn(ctx.log(), "{}: a sample of {} bytes does not decode as {} (kept in {} only)",
                                 ctx.topic(name), s.size(), topics::vehicle_topic(name).ros_type, config.mcap.file);
            return;
          }
          on_msg(*m, meta);
        });
  }

  /// A raw reader of vehicle topic `name` whose samples go into flight.mcap only (no CSV).
  std::unique_ptr<dds::RawReader> record_only(const std::string& name, const dds::Qos& qos) {
    const auto& topic = topics::vehicle_topic(name);
    const int channel = mcap->add(topic, ctx.topic(name));
    if (channel < 0) return nullptr;  // MCAP off: nothing to record it into
    return std::make_unique<dds::RawReader>(
        ctx.participant(), ctx.topic(name), topic.type, qos,
        [this, channel](dds::SerializedSample& s, const dds::SampleMeta& meta) { mcap->record(channel, s, meta); });
  }

  Impl(app::Context& c, const RecorderConfig& cfg) : ctx(c), config(cfg), dir(cfg.output_dir) {
    std::filesystem::create_directories(dir);
    mcap = std::make_unique<McapRecording>(dir, config.mcap, ctx.log());
    odom_csv = std::make_unique<Csv>(dir / "odometry.csv", "t_s,stamp_ns,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,roll_rad,pitch_rad,yaw_rad");
    ref_csv = std::make_unique<Csv>(dir / "reference.csv", "t_s,stamp_ns,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,yaw_rad,points");
    cmd_csv = std::make_unique<Csv>(dir / "command.csv",
                                    "t_s,controller,seq,status,iterations,cost,thrust0_mps2,roll0_rad,pitch0_rad,"
                                    "yaw_rate0_rad_s,plan_steps,delay_comp_s");
    timing_csv = std::make_unique<Csv>(dir / "loop_timing.csv",
                                       "t_s,controller,seq,t_ttre_ms,t_exec_ms,t_tter_ms,rtt_ms,solve_ms,clock_offset_ms,offset_exact");
    status_csv = std::make_unique<Csv>(dir / "relay_status.csv",
                                       "t_s,state,active_controller,accepted,rejected_stale,rejected_order,"
                                       "rejected_nonfinite,rejected_range,rejected_coverage,controller_switches,last_command_rtt_ms");
    diag_csv = std::make_unique<Csv>(dir / "mpc_diagnostics.csv",
                                     "t_s,controller,backend,seq,status,iterations,cost,solve_time_us,max_defect,"
                                     "odom_rejected_nonfinite,odom_rejected_stale,odom_rejected_order,solver_failures,"
                                     "odom_rejected_future");
    att_csv = std::make_unique<Csv>(dir / "attitude_command.csv", "t_s,roll_rad,pitch_rad,yaw_rate_rad_s,thrust_n");
    cpu_csv = std::make_unique<Csv>(dir / "cpu.csv", "t_s,source,us_pct,sy_pct");

    for (const auto& name : split(config.cpu_processes, ',')) cpu_sources.push_back({name, "process", "", {}, {}, {}});
    for (const auto& pair : split(config.cpu_cgroups, ',')) {
      const auto eq = pair.find('=');
      if (eq == std::string::npos)
        throw params::ConfigError("cpu.cgroups: '" + pair + "' is not name=/sys/fs/cgroup/... (e.g. mpc=/sys/fs/cgroup/system.slice/docker-ID.scope)");
      cpu_sources.push_back({pair.substr(0, eq), "cgroup", pair.substr(eq + 1), {}, {}, {}});
    }
    cpu_sources.push_back({"host", "host", "", {}, {}, {}});

    const auto stream = dds::Qos::stream(50);
    odom_reader = subscribe<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>(
        config.odometry_topic, dds::Qos::state(), [this](const nav_msgs::msg::Odometry& m, const dds::SampleMeta&) {
          OdometrySample s;
          if (!convert::from_msg(m, s)) return;
          const Eigen::Vector3d rpy = euler_zyx_rad(s.q_W_B);
          odom_csv->row(rel_s(s.stamp_ns), s.stamp_ns, s.p_W.x(), s.p_W.y(), s.p_W.z(), s.v_W.x(), s.v_W.y(), s.v_W.z(),
                        rpy.x(), rpy.y(), rpy.z());
          std::lock_guard<std::mutex> lock(mutex);
          odom.emplace_back(s.stamp_ns, s.p_W);
          if (!ref.empty()) {
            auto it = ref.lower_bound(s.stamp_ns);
            if (it != ref.end()) last_err = (it->second - s.p_W).norm();
          }
          odom_count.fetch_add(1);
        });
    ref_reader = subscribe<trajectory_msgs::msg::MultiDOFJointTrajectory, trajectory_msgs::msg::MultiDOFJointTrajectoryPubSubType>(
        "reference", dds::Qos::state(),
        [this](const trajectory_msgs::msg::MultiDOFJointTrajectory& m, const dds::SampleMeta&) {
          ReferencePreview pv;
          if (!convert::from_msg(m, pv)) return;
          const auto& s0 = pv.samples.front();
          ref_csv->row(rel_s(s0.t_ns), s0.t_ns, s0.p_W.x(), s0.p_W.y(), s0.p_W.z(), s0.v_W.x(), s0.v_W.y(), s0.v_W.z(),
                       s0.yaw_rad, pv.samples.size());
          std::lock_guard<std::mutex> lock(mutex);
          if (first_ref_ns == 0) first_ref_ns = s0.t_ns;
          for (const auto& s : pv.samples) ref[s.t_ns] = s.p_W;
        });
    // What the MPC publishes is read best-effort: a reliable reader answers the writer's heartbeats
    // with ACKNACKs that the MPC process must receive and handle at 100 Hz per topic (measuring must
    // not load the measured controller; docs/results.md). Loss on the edge host is nil; gaps show
    // in the seq columns.
    dds::Qos edge_stream = stream;
    edge_stream.reliable = false;
    dds::Qos cmd_qos = edge_stream;
    cmd_qos.exclusive_ownership = config.exclusive_ownership;
    // Fast DDS passes ownership on when the owner misses the reader's DEADLINE (or its liveliness
    // ends): a reader without one stayed on a killed primary and recorded no command of the standby.
    if (config.exclusive_ownership) cmd_qos.deadline_s = config.command_deadline_s;
    cmd_reader = subscribe<edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType>(
        "mpc/command", cmd_qos, [this](const edgefly::msg::MpcCommand& m, const dds::SampleMeta&) {
          const bool has = !m.plan().empty();
          cmd_csv->row(rel_s(now_wall_ns()), m.controller_id(), m.seq(), int(m.status()), m.iterations(), m.cost(),
                       has ? m.plan()[0].thrust_mps2() : NAN, has ? m.plan()[0].roll_rad() : NAN,
                       has ? m.plan()[0].pitch_rad() : NAN, has ? m.plan()[0].yaw_rate_rad_s() : NAN, m.plan().size(),
                       m.delay_compensation_s());
          std::lock_guard<std::mutex> lock(mutex);
          commands_seen.emplace(m.controller_id(), m.seq());
          controllers.insert(m.controller_id());
          // Solver statistics of the commands that flew (the MPC's diagnostics are decimated).
          status_counts[command_status_name(m.status())]++;
          iterations.push_back(m.iterations());
        });
    timing_reader = subscribe<edgefly::msg::LoopTiming, edgefly::msg::LoopTimingPubSubType>(
        "relay/loop_timing", stream, [this](const edgefly::msg::LoopTiming& m, const dds::SampleMeta&) {
          timing_csv->row(rel_s(convert::from_msg_time(m.header().stamp())), m.controller_id(), m.seq(), m.t_ttre_ms(),
                          m.t_exec_ms(), m.t_tter_ms(), m.rtt_ms(), m.solve_ms(), m.clock_offset_ms(),
                          m.offset_exact() ? 1 : 0);
          std::lock_guard<std::mutex> lock(mutex);
          if (chain_complete(m.t_ttre_ms(), m.t_exec_ms(), m.t_tter_ms(), m.rtt_ms()))
            timed_commands.emplace(m.controller_id(), m.seq());
          rtt.push_back(m.rtt_ms());
          ttre.push_back(m.t_ttre_ms());
          exec.push_back(m.t_exec_ms());
          tter.push_back(m.t_tter_ms());
          solve.push_back(m.solve_ms());
          (m.offset_exact() ? split_exact : split_estimated)++;
          timing_arrivals.push_back(convert::from_msg_time(m.header().stamp()));
        });
    status_reader = subscribe<edgefly::msg::RelayStatus, edgefly::msg::RelayStatusPubSubType>(
        "relay/status", dds::Qos::status(),
        [this](const edgefly::msg::RelayStatus& m, const dds::SampleMeta&) {
          const std::string state = relay_state_name(m.state());
          status_csv->row(rel_s(convert::from_msg_time(m.header().stamp())), state, m.active_controller(), m.accepted(),
                          m.rejected_stale(), m.rejected_order(), m.rejected_nonfinite(), m.rejected_range(),
                          m.rejected_coverage(), m.controller_switches(), m.last_command_rtt_ms());
          std::lock_guard<std::mutex> lock(mutex);
          states_visited.insert(state);
          if (state_sequence.empty() || state_sequence.back() != state) state_sequence.push_back(state);
          // Under hot standby the command topic is EXCLUSIVE and this SHARED reader sees no commands:
          // the relay's status still names who is being played.
          if (!m.active_controller().empty()) controllers.insert(m.active_controller());
          last_status = m;
          have_status = true;
        });
    diag_reader = subscribe<edgefly::msg::MpcDiagnostics, edgefly::msg::MpcDiagnosticsPubSubType>(
        "mpc/diagnostics", edge_stream, [this](const edgefly::msg::MpcDiagnostics& m, const dds::SampleMeta&) {
          diag_csv->row(rel_s(convert::from_msg_time(m.header().stamp())), m.controller_id(), m.backend(), m.seq(),
                        int(m.status()), m.iterations(), m.cost(), m.solve_time_us(), m.max_defect(),
                        m.odom_rejected_nonfinite(), m.odom_rejected_stale(), m.odom_rejected_order(),
                        m.solver_failures(), m.odom_rejected_future());
          std::lock_guard<std::mutex> lock(mutex);
          auto& span = solve_span[m.controller_id()];  // the replica's cumulative solve counter
          if (span.first == 0) span.first = m.solves();
          span.second = m.solves();
        });
    att_reader = subscribe<mav_msgs::msg::RollPitchYawrateThrust, mav_msgs::msg::RollPitchYawrateThrustPubSubType>(
        "command/roll_pitch_yawrate_thrust", dds::Qos::state(),
        [this](const mav_msgs::msg::RollPitchYawrateThrust& m, const dds::SampleMeta&) {
          att_csv->row(rel_s(convert::from_msg_time(m.header().stamp())), m.roll(), m.pitch(), m.yaw_rate(),
                       m.thrust().z());
        });

    // The reference generator's current sample as a pose (Foxglove draws it; reference.csv has its values).
    setpoint_reader = record_only("setpoint", dds::Qos::state());

    cpu_thread = std::thread([this] { sample_cpu(); });
  }

  void sample_cpu() {
    const auto period = std::chrono::duration<double>(1.0 / config.cpu_rate_hz);
    while (!stop.load()) {
      const double wall = ns_to_s(now_mono_ns());
      for (auto& src : cpu_sources) {
        std::optional<CpuTimes> t;
        if (src.kind == "process") {
          CpuTimes sum;
          const auto pids = find_pids_by_name(src.name);
          double rss_mib = 0.0;
          for (int pid : pids) {
            if (auto pt = read_process_cpu(pid)) {
              sum.user_s += pt->user_s;
              sum.system_s += pt->system_s;
            }
            rss_mib += read_process_rss_mib(pid).value_or(0.0);
          }
          src.rss_max_mib = std::max(src.rss_max_mib, rss_mib);
          if (!pids.empty()) t = sum;
        } else if (src.kind == "cgroup") {
          t = read_cgroup_cpu(src.cgroup);
        } else {
          t = read_host_cpu();
        }
        if (!t) continue;
        if (auto r = src.rate.update(*t, wall)) {
          // A restarted process resets its counters: drop negative intervals.
          if (r->first < 0 || r->second < 0) continue;
          src.us.push_back(r->first);
          src.sy.push_back(r->second);
          cpu_csv->row(rel_s(now_wall_ns()), src.name, r->first, r->second);
        }
      }
      std::this_thread::sleep_for(period);
    }
  }

  void progress() {
    std::lock_guard<std::mutex> lock(mutex);
    const double dur = ctx.options().duration_s;
    const double med_rtt = rtt.empty() ? NAN : stats::percentile(std::vector<double>(rtt.end() - std::min<std::size_t>(rtt.size(), 100), rtt.end()), 0.5);
    ctx.log().info("[{:6.1f}/{:s} s] RTT {:5.2f} ms | error {:5.3f} m | relay {:8s} | commands {:6d} | odometry {:6d}",
                   ctx.elapsed_s(), dur > 0 ? fmt::format("{:.0f}", dur) : std::string("inf"), med_rtt, last_err,
                   have_status ? relay_state_name(last_status.state()) : "-", commands_seen.size(), odom_count.load());
    // The vehicle is heard but the relay is not: a run folder without the relay's side is no use.
    warn_once(warned_no_status, !have_status && odom_count.load() > 0, [&] {
      return fmt::format("odometry arrives but no {} for {:.0f} s: is the relay running on this domain? With "
                         "security on, both need identities from one PKI (scripts/make-pki) and the recorder's permissions",
                         ctx.topic("relay/status"), kNoStatusWarnS);
    });
    // The MPC solves (so a reference is on the domain) but none reaches the recorder: tracking stays
    // empty (what Fast DDS 2.9.1's secure discovery race did before the auth guard, docs/security.md).
    warn_once(warned_no_ref, ref.empty() && !commands_seen.empty(), [&] {
      return fmt::format("the MPC's commands arrive but no {} for {:.0f} s ({} writer(s) matched): tracking errors stay "
                         "empty; with security on, the reference generator's and the recorder's identities must come "
                         "from one PKI",
                         ctx.topic("reference"), kNoStatusWarnS, ref_reader ? ref_reader->matched() : -1);
    });
  }

  // Logs message() once, when `missing` still holds kNoStatusWarnS into the run.
  template <class Message>
  void warn_once(bool& warned, bool missing, Message message) {
    if (warned || !missing || ctx.elapsed_s() <= kNoStatusWarnS) return;
    ctx.log().warn("{}", message());
    warned = true;
  }

  nlohmann::json summary() {
    std::lock_guard<std::mutex> lock(mutex);
    nlohmann::json j;
    j["namespace"] = ctx.ns();
    j["duration_s"] = ctx.elapsed_s();
    // Tracking: reference at each odometry stamp (nearest preview grid point at or after it, within 20 ms).
    const Tracking tr = tracking_errors(odom, ref, first_ref_ns, config.settle_s, 20'000'000);
    std::ofstream track(dir / "tracking.csv");
    track << "t_s,x_m,y_m,z_m,x_ref_m,y_ref_m,z_ref_m,error_m\n";
    for (const auto& pt : tr.points)
      track << rel_s(pt.t_ns) << "," << pt.p_W.x() << "," << pt.p_W.y() << "," << pt.p_W.z() << "," << pt.ref_W.x()
            << "," << pt.ref_W.y() << "," << pt.ref_W.z() << "," << pt.error_m << "\n";
    const stats::Stats &es = tr.error_m, &ess = tr.error_after_settle_m;
    j["tracking"] = {{"samples", es.count}, {"rms_error_m", es.rms}, {"max_error_m", es.max},
                     {"samples_after_ramp", ess.count}, {"rms_error_after_ramp_m", ess.rms},
                     {"max_error_after_ramp_m", ess.max}, {"settle_s", config.settle_s},
                     {"odometry_topic", config.odometry_topic}};
    const GapStats gap = max_gap(timing_arrivals);
    const ChainStats chain = chain_fraction(commands_seen, timed_commands);
    j["timing"] = {{"rtt_ms", stats::summary_json(rtt)}, {"t_ttre_ms", stats::summary_json(ttre)},
                   {"t_exec_ms", stats::summary_json(exec)}, {"t_tter_ms", stats::summary_json(tter)},
                   {"solve_ms", stats::summary_json(solve)},
                   {"commands_seen", chain.commands}, {"commands_timed", chain.complete},
                   {"complete_chain_fraction", chain.fraction}};
    // How T_ttre / T_tter were split (the relay's timing.clocks, or one host): exact, or an NTP-style
    // estimate that puts half of any asymmetry of the link on each leg.
    j["timing"]["split"] = {{"exact_samples", split_exact}, {"estimated_samples", split_estimated},
                            {"label", split_estimated == 0 ? (split_exact == 0 ? "none" : "exact (one clock)")
                                      : split_exact == 0 ? "estimated, assumes a symmetric link"
                                                         : "mixed: estimated samples assume a symmetric link"}};
    nlohmann::json relay;
    relay["states_visited"] = std::vector<std::string>(states_visited.begin(), states_visited.end());
    relay["state_sequence"] = state_sequence;
    relay["final_state"] = have_status ? relay_state_name(last_status.state()) : "NONE";
    relay["accepted"] = have_status ? last_status.accepted() : 0;
    relay["rejected"] = {{"stale", have_status ? last_status.rejected_stale() : 0},
                         {"order", have_status ? last_status.rejected_order() : 0},
                         {"nonfinite", have_status ? last_status.rejected_nonfinite() : 0},
                         {"range", have_status ? last_status.rejected_range() : 0},
                         {"coverage", have_status ? last_status.rejected_coverage() : 0}};
    relay["controller_switches"] = have_status ? last_status.controller_switches() : 0;
    relay["active_controllers"] = std::vector<std::string>(controllers.begin(), controllers.end());
    relay["max_command_gap_ms"] = gap.max_ms;
    relay["command_gap_intervals"] = gap.intervals;
    j["relay"] = relay;
    const stats::Stats its = stats::summarize(iterations);
    // Solves of every replica in the recording window, from the diagnostics' cumulative counters
    // (published every diagnostics_every solves, so the ends are exact to that many).
    std::uint64_t solves = 0;
    for (const auto& [id, span] : solve_span) solves += span.second - span.first + 1;
    j["mpc"] = {{"solves", solves}, {"iterations_mean", its.mean}, {"iterations_samples", its.count},
                {"status_counts", status_counts}};
    nlohmann::json cpu = nlohmann::json::object();
    for (const auto& src : cpu_sources) {
      const stats::Stats us = stats::summarize(src.us), sy = stats::summarize(src.sy);
      cpu[src.kind == "host" ? "host" : src.name] = {{"kind", src.kind}, {"samples", us.count}, {"us_pct", us.mean},
                                                      {"sy_pct", sy.mean}, {"total_pct", us.mean + sy.mean},
                                                      {"total_p99_pct", stats::percentile([&] {
                                                         std::vector<double> t;
                                                         for (std::size_t i = 0; i < src.us.size(); ++i) t.push_back(src.us[i] + src.sy[i]);
                                                         return t;
                                                       }(), 0.99)}};
      if (src.kind == "process") cpu[src.name]["rss_max_mib"] = src.rss_max_mib;
    }
    j["cpu"] = cpu;
    j["cpu"]["cores"] = std::thread::hardware_concurrency();
    return j;
  }
};

RecorderNode::RecorderNode(app::Context& ctx, const RecorderConfig& config)
    : impl_(std::make_unique<Impl>(ctx, config)) {}

RecorderNode::~RecorderNode() {
  impl_->stop.store(true);
  if (impl_->cpu_thread.joinable()) impl_->cpu_thread.join();
}

void RecorderNode::run() {
  auto& ctx = impl_->ctx;
  ctx.serve_http([] { return metrics::Health{}; });
  ctx.log().info("recording {} into {} (waiting for {} ...)", ctx.ns(), impl_->dir.string(), ctx.topic(impl_->config.odometry_topic));
  const auto period = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(impl_->config.progress_period_s > 0 ? impl_->config.progress_period_s : 1.0));
  bool warned = false;
  while (!ctx.sleep_or_shutdown(period)) {
    if (impl_->odom_count.load() == 0 && ctx.elapsed_s() > impl_->config.wait_for_data_s) {
      throw std::runtime_error("no odometry on " + ctx.topic(impl_->config.odometry_topic) + " within " +
                               std::to_string(impl_->config.wait_for_data_s) +
                               " s (is the state publisher running, same domain id and discovery?)");
    }
    if (impl_->odom_count.load() == 0 && !warned && ctx.elapsed_s() > 5.0) {
      ctx.log().info("waiting for {} ...", ctx.topic(impl_->config.odometry_topic));
      warned = true;
    }
    if (impl_->config.progress_period_s > 0) impl_->progress();
    impl_->mcap->tick();
  }
  // Samples arriving from here on are in neither flight.mcap nor the CSVs (their counts match).
  impl_->mcap->close();
  if (const auto n = impl_->undecodable.load(); n > 0)
    ctx.log().warn("{} samples did not decode: in {} as received, not in the CSVs", n, impl_->config.mcap.file);
  impl_->stop.store(true);
  if (impl_->cpu_thread.joinable()) impl_->cpu_thread.join();
  const auto j = impl_->summary();
  std::ofstream(impl_->dir / "summary.json") << j.dump(2) << "\n";
  for (auto* c : {impl_->odom_csv.get(), impl_->cmd_csv.get(), impl_->timing_csv.get(), impl_->status_csv.get(),
                  impl_->diag_csv.get(), impl_->att_csv.get(), impl_->cpu_csv.get(), impl_->ref_csv.get()})
    c->flush();
  ctx.log().info("wrote {}/summary.json: RTT median {:.2f} ms, RMS error after ramp {:.3f} m, relay {}",
                 impl_->dir.string(), j["timing"]["rtt_ms"]["median"].get<double>(),
                 j["tracking"]["rms_error_after_ramp_m"].get<double>(), j["relay"]["final_state"].get<std::string>());
}

}  // namespace edgefly::recorder
