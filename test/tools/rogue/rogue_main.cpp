// edgefly-rogue: TEST ONLY. A rogue DDS participant (security off) that floods a vehicle's MPC
// command and odometry topics with garbage at rate_hz each: non-finite, stale, reordered, duplicated,
// out-of-range, future-stamped and non-covering samples, built from (or replayed verbatim from) the
// genuine traffic it overhears. It impersonates the real controller_id, the worst case for the
// relay's per-controller ordering. At the end it prints and writes (report) how many of each kind it
// sent and which rejection counter each one must land in, so the resilience suite can check that
// every one was refused and nothing reached the vehicle (test/system/resilience, docs/resilience.md).
#include "edgefly/common/app.hpp"
#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"

#include <edgefly/msg/MpcCommandPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <deque>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>

namespace edgefly::rogue {
namespace {

namespace fdds = eprosima::fastdds::dds;
using CommandMsg = edgefly::msg::MpcCommand;
using OdomMsg = nav_msgs::msg::Odometry;

struct Config {
  double rate_hz = 1000.0;           // per stream
  bool commands = true;              // flood rt/<ns>/mpc/command
  bool odometry = true;              // flood rt/<ns>/odometry
  std::string impersonate = "mpc-a"; // controller_id put on synthesised commands
  double warmup_s = 1.2;             // listen this long first: "stale" replays need 1 s of history
  std::string report;                // JSON file with the counts ("" = stdout only)
  void bind(params::Table& t) {
    t.add("rate_hz", &rate_hz, "samples per second on each flooded topic", 1.0, 20000.0);
    t.add("commands", &commands, "flood the MPC command topic");
    t.add("odometry", &odometry, "flood the odometry topic");
    t.add("impersonate", &impersonate, "controller_id of synthesised commands (the real MPC's is the worst case)");
    t.add("warmup_s", &warmup_s, "listen this long before sending (stale replays need history)", 0.0, 60.0);
    t.add("report", &report, "write the counts as JSON to this file");
  }
};

// Garbage kinds and the counter each must be counted in (relay for commands, MPC for odometry).
struct Kind {
  const char* name;
  const char* expect;
};
constexpr Kind kCommandKinds[] = {
    {"nonfinite", "nonfinite"},   // NaN in the plan
    {"stale", "stale"},           // a genuine command from >= 1 s ago, replayed
    {"reordered", "order"},       // a genuine command from a few periods ago, replayed
    {"duplicate", "order"},       // the newest genuine command, replayed verbatim
    {"range_thrust", "range"},    // thrust far above vehicle.thrust_max_mps2
    {"future", "range"},          // odometry stamp 1 s in the robot's future
    {"bad_dt", "range"},          // dt_s = 0
    {"coverage", "coverage"},     // fresh and newer, but the plan ended 10 s ago
};
constexpr Kind kOdomKinds[] = {
    {"nonfinite", "nonfinite"},       // NaN position
    {"bad_quaternion", "nonfinite"},  // |q| = sqrt(2)
    {"stale", "order"},               // a genuine sample from >= 1 s ago, replayed
    {"reordered", "order"},           // a genuine sample from ~30 ms ago, replayed
    {"duplicate", "order"},           // the newest genuine sample, replayed verbatim
    {"future", "future"},             // stamped 10 s ahead (edgefly-mpc counts it apart from range)
    {"range_position", "range"},      // 1e6 m away
    {"range_speed", "range"},         // 1e4 m/s
};
constexpr int kKinds = 8;

/// FNV-1a of a writer GUID, the same hash dds::Reader puts in SampleMeta::writer_id.
std::uint64_t writer_hash(const eprosima::fastrtps::rtps::GUID_t& guid) {
  const eprosima::fastrtps::rtps::InstanceHandle_t handle(guid);
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < 16; ++i) h = (h ^ handle.value[i]) * 1099511628211ULL;
  return h;
}

template <class Msg>
struct History {
  std::deque<std::pair<TimeNs, Msg>> items;  // (mono arrival, sample), oldest first
  void push(TimeNs t, const Msg& m) {
    items.emplace_back(t, m);
    while (!items.empty() && t - items.front().first > 3'000'000'000LL) items.pop_front();
  }
  /// The newest sample at least age_ns old.
  std::optional<Msg> older_than(TimeNs now, TimeNs age_ns) const {
    for (auto it = items.rbegin(); it != items.rend(); ++it)
      if (now - it->first >= age_ns) return it->second;
    return std::nullopt;
  }
  /// How far back the history reaches (0 when empty).
  TimeNs span(TimeNs now) const { return items.empty() ? 0 : now - items.front().first; }
  std::optional<Msg> newest() const {
    if (items.empty()) return std::nullopt;
    return items.back().second;
  }
};

/// A raw DataWriter (the wrapper hides its GUID, which the listeners need to ignore our own samples).
template <class Msg, class PubSub>
class RawWriter {
 public:
  RawWriter(dds::Participant& p, const std::string& topic, const dds::Qos& qos) : p_(p) {
    w_ = p.publisher()->create_datawriter(p.topic<PubSub>(topic), dds::writer_qos(qos));
    if (!w_) throw std::runtime_error("rogue: cannot create a writer on " + topic);
    id_ = writer_hash(w_->guid());
  }
  ~RawWriter() { p_.publisher()->delete_datawriter(w_); }
  RawWriter(const RawWriter&) = delete;
  RawWriter& operator=(const RawWriter&) = delete;
  void write(const Msg& m) { w_->write(const_cast<Msg*>(&m)); }
  std::uint64_t id() const { return id_; }

 private:
  dds::Participant& p_;
  fdds::DataWriter* w_ = nullptr;
  std::uint64_t id_ = 0;
};

CommandMsg synthetic_command(const std::string& id, TimeNs now) {
  CommandMsg c;
  c.controller_id(id);
  c.seq(1);
  c.header().frame_id("world");
  c.dt_s(0.01);
  c.plan().resize(100);
  for (auto& u : c.plan()) u.thrust_mps2(kGravity_mps2);
  for (auto* t : {&c.odom_stamp(), &c.odom_receive_stamp(), &c.solve_start_stamp(), &c.solve_end_stamp(),
                  &c.send_stamp(), &c.plan_start_stamp()})
    *t = convert::to_msg_time(now);
  return c;
}

void run(app::Context& ctx, const Config& config) {
  auto& p = ctx.participant();
  RawWriter<CommandMsg, edgefly::msg::MpcCommandPubSubType> cmd_writer(p, ctx.topic("mpc/command"), dds::Qos::command());
  RawWriter<OdomMsg, nav_msgs::msg::OdometryPubSubType> odom_writer(p, ctx.topic("odometry"), dds::Qos::state());

  std::mutex mutex;
  History<CommandMsg> real_cmds;
  History<OdomMsg> real_odom;
  std::uint64_t real_cmd_count = 0, real_odom_count = 0;
  // Overhearing must be best-effort: a reliable reader does not match the MPC's best-effort command
  // writer (Qos::command), and the replay kinds would then be skipped for lack of history.
  dds::Qos overhear = dds::Qos::stream(50);
  overhear.reliable = false;
  dds::Reader<CommandMsg, edgefly::msg::MpcCommandPubSubType> cmd_reader(
      p, ctx.topic("mpc/command"), overhear, [&](const CommandMsg& m, const dds::SampleMeta& meta) {
        if (meta.writer_id == cmd_writer.id()) return;  // our own garbage
        std::lock_guard<std::mutex> lock(mutex);
        real_cmds.push(now_mono_ns(), m);
        ++real_cmd_count;
      });
  dds::Reader<OdomMsg, nav_msgs::msg::OdometryPubSubType> odom_reader(
      p, ctx.topic("odometry"), dds::Qos::state(), [&](const OdomMsg& m, const dds::SampleMeta& meta) {
        if (meta.writer_id == odom_writer.id()) return;
        std::lock_guard<std::mutex> lock(mutex);
        real_odom.push(now_mono_ns(), m);
        ++real_odom_count;
      });
  ctx.serve_http([] { return metrics::Health{}; });
  ctx.log().warn("ROGUE: listening {:.1f} s, then flooding {}{}{} at {:.0f} Hz each (impersonating {})",
                 config.warmup_s, config.commands ? ctx.topic("mpc/command") : "", config.commands && config.odometry ? " and " : "",
                 config.odometry ? ctx.topic("odometry") : "", config.rate_hz, config.impersonate);
  if (ctx.sleep_or_shutdown(std::chrono::nanoseconds(static_cast<TimeNs>(config.warmup_s * 1e9)))) return;
  // The 1 s-old replays need 1 s of genuine history, which discovery may have delayed past warmup_s:
  // wait for it (at most kHistoryWait), or the first ticks of those kinds would be skipped.
  constexpr TimeNs kReplayAge = 1'000'000'000, kHistoryWait = 5'000'000'000;
  for (const TimeNs until = now_mono_ns() + kHistoryWait;;) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      const TimeNs now = now_mono_ns();
      const bool cmds_ok = !config.commands || real_cmds.span(now) > kReplayAge + 50'000'000;
      const bool odom_ok = !config.odometry || real_odom.span(now) > kReplayAge + 50'000'000;
      if (cmds_ok && odom_ok) break;
      if (now > until) {
        ctx.log().warn("ROGUE: after {:.1f} s of extra listening the genuine history spans {:.2f} s (commands) and "
                       "{:.2f} s (odometry), short of the 1 s the stale replays need; they are skipped until it does",
                       ns_to_s(kHistoryWait), ns_to_s(real_cmds.span(now)), ns_to_s(real_odom.span(now)));
        break;
      }
    }
    if (ctx.sleep_or_shutdown(std::chrono::milliseconds(10))) return;
  }

  std::array<std::uint64_t, kKinds> cmd_sent{}, odom_sent{}, cmd_skipped{}, odom_skipped{};
  RateLoop loop(config.rate_hz);
  const TimeNs start = now_mono_ns();
  for (std::uint64_t tick = 0; !ctx.shutdown_requested(); ++tick) {
    loop.wait();
    const TimeNs mono = now_mono_ns(), wall = now_wall_ns();
    const int k = static_cast<int>(tick % kKinds);
    std::optional<CommandMsg> cmd;
    std::optional<OdomMsg> odom;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (config.commands) {
        const auto newest = real_cmds.newest();
        CommandMsg base = newest ? *newest : synthetic_command(config.impersonate, wall);
        base.controller_id(config.impersonate);
        switch (k) {
          case 0: base.seq(base.seq() + 1); base.plan()[base.plan().size() / 2].roll_rad(NAN); cmd = base; break;
          case 1: cmd = real_cmds.older_than(mono, kReplayAge); break;
          case 2: cmd = real_cmds.older_than(mono, 30'000'000); break;
          case 3: cmd = newest; break;
          case 4: base.seq(base.seq() + 1); for (auto& u : base.plan()) u.thrust_mps2(60.0); cmd = base; break;
          case 5: base.seq(base.seq() + 1); base.odom_stamp(convert::to_msg_time(wall + 1'000'000'000)); cmd = base; break;
          case 6: base.seq(base.seq() + 1); base.dt_s(0.0); cmd = base; break;
          case 7:
            base.seq(base.seq() + 1000);
            base.odom_stamp(convert::to_msg_time(wall - 1'000'000));
            base.plan_start_stamp(convert::to_msg_time(wall - 10'000'000'000LL));
            cmd = base;
            break;
        }
      }
      if (config.odometry) {
        const auto newest = real_odom.newest();
        if (newest) {
          OdomMsg base = *newest;
          const auto bump = [&] {  // newer than the genuine sample, so only the check under test can stop it
            base.header().stamp(convert::to_msg_time(convert::from_msg_time(base.header().stamp()) + 1000));
          };
          switch (k) {
            case 0: bump(); base.pose().pose().position().x(NAN); odom = base; break;
            case 1: bump(); base.pose().pose().orientation().w(1.0); base.pose().pose().orientation().x(1.0); odom = base; break;
            case 2: odom = real_odom.older_than(mono, kReplayAge); break;
            case 3: odom = real_odom.older_than(mono, 30'000'000); break;
            case 4: odom = newest; break;
            case 5: base.header().stamp(convert::to_msg_time(wall + 10'000'000'000LL)); odom = base; break;
            case 6: bump(); base.pose().pose().position().x(1e6); odom = base; break;
            case 7: bump(); base.twist().twist().linear().x(1e4); odom = base; break;
          }
        }
      }
    }
    if (config.commands) {
      if (cmd) {
        cmd_writer.write(*cmd);
        ++cmd_sent[static_cast<std::size_t>(k)];
      } else {
        ++cmd_skipped[static_cast<std::size_t>(k)];
      }
    }
    if (config.odometry) {
      if (odom) {
        odom_writer.write(*odom);
        ++odom_sent[static_cast<std::size_t>(k)];
      } else {
        ++odom_skipped[static_cast<std::size_t>(k)];
      }
    }
  }

  nlohmann::json j;
  j["duration_s"] = ns_to_s(now_mono_ns() - start);
  j["rate_hz"] = config.rate_hz;
  j["genuine_commands_heard"] = real_cmd_count;
  j["genuine_odometry_heard"] = real_odom_count;
  const auto table = [](const Kind (&kinds)[kKinds], const std::array<std::uint64_t, kKinds>& sent,
                        const std::array<std::uint64_t, kKinds>& skipped) {
    nlohmann::json t = nlohmann::json::object(), by_reason = nlohmann::json::object();
    std::uint64_t total = 0;
    for (int i = 0; i < kKinds; ++i) {
      const auto n = sent[static_cast<std::size_t>(i)];
      t[kinds[i].name] = {{"sent", n}, {"skipped", skipped[static_cast<std::size_t>(i)]}, {"expect", kinds[i].expect}};
      by_reason[kinds[i].expect] = by_reason.value(kinds[i].expect, std::uint64_t{0}) + n;
      total += n;
    }
    return nlohmann::json{{"kinds", t}, {"by_expected_reason", by_reason}, {"total", total}};
  };
  if (config.commands) j["commands"] = table(kCommandKinds, cmd_sent, cmd_skipped);
  if (config.odometry) j["odometry"] = table(kOdomKinds, odom_sent, odom_skipped);
  ctx.log().warn("ROGUE: sent {} commands, {} odometry samples of garbage", config.commands ? j["commands"]["total"].get<std::uint64_t>() : 0,
                 config.odometry ? j["odometry"]["total"].get<std::uint64_t>() : 0);
  std::cout << j.dump() << std::endl;
  if (!config.report.empty()) std::ofstream(config.report) << j.dump(2) << "\n";
}

}  // namespace
}  // namespace edgefly::rogue

int main(int argc, char** argv) {
  edgefly::rogue::Config config;
  return edgefly::app::run(
      argc, argv, {"edgefly-rogue", "TEST ONLY: floods command and odometry topics with garbage", "rogue"},
      [&](edgefly::params::Table& t, CLI::App&) { config.bind(t); },
      [&](edgefly::app::Context& ctx) { edgefly::rogue::run(ctx, config); });
}
