// One safety check, both MPCs: the same rogue odometry - non-finite, a bad quaternion, out of range
// (position, speed), future-stamped, duplicated, reordered, stale - published once over real DDS to
// a running edgefly-mpc and a running edgefly-mpc-fleet on the same namespace, is refused by both
// and counted by reason in each one's /metrics; genuine odometry in the same test, before and
// after the flood, is accepted and solved by both (their commands arrive). Both executables judge
// odometry through mpc::InputGate (mpc_cycle.hpp): this test shows each really does.
#include "process.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"
#include "edgefly/common/message_io.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

using namespace std::chrono_literals;
using edgefly::TimeNs;
using edgefly::test::Process;

namespace {

constexpr TimeNs kMs = 1'000'000;
const char* const kReasons[] = {"nonfinite", "range", "future", "order", "stale"};

/// Sum of the series of `name` whose labels contain `label` in the /metrics text at port (-1: no answer).
double scrape(int port, const std::string& name, const std::string& label) {
  httplib::Client cli("127.0.0.1", port);
  cli.set_connection_timeout(2, 0);
  cli.set_read_timeout(2, 0);
  const auto res = cli.Get("/metrics");
  if (!res || res->status != 200) return -1.0;
  std::istringstream in(res->body);
  double sum = 0.0;
  for (std::string line; std::getline(in, line);) {
    // name{labels} value, or the bare name when a series has no label
    const bool series = line.rfind(name + "{", 0) == 0 || line.rfind(name + " ", 0) == 0;
    if (!series || line.find(label) == std::string::npos) continue;
    sum += std::stod(line.substr(line.rfind(' ') + 1));
  }
  return sum;
}

struct Mpc {
  std::string what;
  int port;
  std::unique_ptr<Process> process;
  double metric(const std::string& name, const std::string& label = "") const { return scrape(port, name, label); }
  double rejected(const std::string& reason) const {
    return metric("edgefly_mpc_odom_rejected_total", "reason=\"" + reason + "\"");
  }
};

edgefly::OdometrySample hover(TimeNs stamp_ns) {
  edgefly::OdometrySample s;
  s.stamp_ns = stamp_ns;
  s.p_W = {0.0, 0.0, 1.0};
  return s;
}

TEST(RogueOdometry, BothMpcsRefuseTheSameRogueSamplesByReasonAndSolveTheGenuine) {
  const std::string pid = std::to_string(getpid());
  const std::string ns = "rogue" + pid + "v1";  // the fleet's namespace_prefix + vehicle 1
  const std::string domain = std::to_string(40 + getpid() % 50);
  // One host, one clock: declared synchronized, so the future and stale checks are on (issue 16: they
  // are off with the default independent clocks).
  const std::vector<std::string> dds = {"--domain-id", domain, "--set", "dds.discovery=simple",
                                        "--set", "dds.interfaces=127.0.0.1", "--set", "timing.clocks=synchronized",
                                        "--log-level", "warn"};
  Mpc single{"edgefly-mpc", edgefly::test::free_port(), nullptr};
  Mpc fleet{"edgefly-mpc-fleet", edgefly::test::free_port(), nullptr};
  {
    std::vector<std::string> a = {"edgefly-mpc", "--namespace", ns, "--set", "controller_id=single",
                                  "--metrics-port", std::to_string(single.port), "--duration", "60"};
    a.insert(a.end(), dds.begin(), dds.end());
    single.process = std::make_unique<Process>(a);
    std::vector<std::string> b = {"edgefly-mpc-fleet", "--vehicles", "1", "--set", "fleet.namespace_prefix=rogue" + pid + "v",
                                  "--set", "controller_id=fleet", "--set", "workers=0",
                                  "--metrics-port", std::to_string(fleet.port), "--duration", "60"};
    b.insert(b.end(), dds.begin(), dds.end());
    fleet.process = std::make_unique<Process>(b);
  }
  for (const Mpc* m : {&single, &fleet})
    ASSERT_TRUE(edgefly::test::wait_until([&] { return m->metric("edgefly_mpc_solves_total") >= 0.0; }, 20s))
        << m->what << " never served /metrics:\n" << m->process->output();

  edgefly::dds::ParticipantOptions opts;
  opts.domain_id = std::stoi(domain);
  opts.discovery = "simple";
  opts.interfaces = "127.0.0.1";
  edgefly::dds::Participant participant(opts, "rogue_odometry_test");
  edgefly::dds::OdometryWriter odom_writer(participant, edgefly::dds::topic_name(ns, "odometry"), edgefly::dds::Qos::state());
  edgefly::dds::ReferenceWriter ref_writer(participant, edgefly::dds::topic_name(ns, "reference"), edgefly::dds::Qos::state());
  std::mutex mutex;
  std::map<std::string, int> commands;  // by controller_id
  edgefly::dds::MpcCommandReader cmd_reader(participant, edgefly::dds::topic_name(ns, "mpc/command"),
                                            edgefly::dds::Qos::command(),
                                            [&](const edgefly::msg::MpcCommand& m, const edgefly::dds::SampleMeta&) {
                                              std::lock_guard<std::mutex> lock(mutex);
                                              ++commands[m.controller_id()];
                                            });
  ASSERT_TRUE(odom_writer.wait_for_matched(2, 20s)) << "odometry: both MPCs' readers must match";
  ASSERT_TRUE(ref_writer.wait_for_matched(2, 20s));
  ASSERT_TRUE(cmd_reader.wait_for_matched(2, 20s));

  nav_msgs::msg::Odometry msg;
  trajectory_msgs::msg::MultiDOFJointTrajectory ref_msg;
  auto send = [&](const edgefly::OdometrySample& s, auto&& edit) {
    edgefly::convert::to_msg(s, "world", ns + "/base_link", msg);
    edit(msg);
    odom_writer.write(msg);
    std::this_thread::sleep_for(5ms);  // paced: each sample taken by both readers (keep-last 1)
  };
  const auto as_is = [](nav_msgs::msg::Odometry&) {};
  auto send_reference = [&] {
    edgefly::ReferencePreview p;
    p.stamp_ns = edgefly::now_wall_ns();
    for (int i = 0; i < 151; ++i) {
      edgefly::ReferenceSample r;
      r.t_ns = p.stamp_ns + i * 10 * kMs;
      r.p_W = {0.0, 0.0, 1.0};
      p.samples.push_back(r);
    }
    edgefly::convert::to_msg(p, "world", ref_msg);
    ref_writer.write(ref_msg);
  };
  std::vector<TimeNs> genuine;  // stamps of the genuine samples sent
  auto genuine_for = [&](std::chrono::milliseconds how_long) {
    const auto end = std::chrono::steady_clock::now() + how_long;
    for (int i = 0; std::chrono::steady_clock::now() < end; ++i) {
      if (i % 10 == 0) send_reference();
      genuine.push_back(edgefly::now_wall_ns());
      send(hover(genuine.back()), as_is);
      std::this_thread::sleep_for(5ms);  // ~100 Hz with the send's own pause
    }
  };
  auto solves_and_commands = [&](const Mpc& m, const char* id) {
    std::lock_guard<std::mutex> lock(mutex);
    return std::make_pair(m.metric("edgefly_mpc_solves_total"), commands[id]);
  };

  // 1. Genuine odometry: accepted and solved by both (the positive control of every refusal below).
  genuine_for(1500ms);
  std::this_thread::sleep_for(200ms);
  const auto [single_solves0, single_cmds0] = solves_and_commands(single, "single");
  const auto [fleet_solves0, fleet_cmds0] = solves_and_commands(fleet, "fleet");
  const double genuine0 = static_cast<double>(genuine.size());
  EXPECT_GE(single_solves0, 0.8 * genuine0) << single.process->output();
  EXPECT_GE(fleet_solves0, 0.8 * genuine0) << fleet.process->output();
  EXPECT_GE(single_cmds0, 0.8 * genuine0);
  EXPECT_GE(fleet_cmds0, 0.8 * genuine0);
  for (const Mpc* m : {&single, &fleet})
    for (const char* r : kReasons) EXPECT_EQ(m->rejected(r), 0.0) << m->what << " " << r << " before the flood";

  // 2. The rogue samples, kN of each kind (the same samples reach both MPCs).
  constexpr int kN = 20;
  std::map<std::string, int> sent;
  for (int i = 0; i < kN; ++i) {
    const TimeNs now = edgefly::now_wall_ns();
    send(hover(now), [](auto& m) { m.pose().pose().position().x(NAN); });
    send(hover(now), [](auto& m) { m.pose().pose().orientation().w(1.4142); });  // |q| = sqrt(2)
    sent["nonfinite"] += 2;
    send(hover(now), [](auto& m) { m.pose().pose().position().y(1e6); });
    send(hover(now), [](auto& m) { m.twist().twist().linear().z(1e4); });
    sent["range"] += 2;
    send(hover(now + 10'000 * kMs), as_is);  // 10 s ahead
    sent["future"] += 1;
    send(hover(genuine.back()), as_is);            // the newest genuine sample again
    send(hover(genuine[genuine.size() - 4]), as_is);  // one from ~30 ms before it
    sent["order"] += 2;
  }
  // Stale: newer than the last accepted sample, but older than max_odom_age_s (0.5 s) on arrival.
  std::this_thread::sleep_for(1000ms);
  for (int i = 1; i <= kN; ++i) send(hover(genuine.back() + i * kMs), as_is);
  sent["stale"] = kN;

  // 3. Genuine again: accepted and solved.
  genuine_for(1000ms);
  std::this_thread::sleep_for(300ms);
  const auto [single_solves1, single_cmds1] = solves_and_commands(single, "single");
  const auto [fleet_solves1, fleet_cmds1] = solves_and_commands(fleet, "fleet");
  const double genuine1 = static_cast<double>(genuine.size()) - genuine0;
  EXPECT_GE(single_solves1 - single_solves0, 0.8 * genuine1);
  EXPECT_GE(fleet_solves1 - fleet_solves0, 0.8 * genuine1);
  EXPECT_GE(single_cmds1 - single_cmds0, 0.8 * genuine1);
  EXPECT_GE(fleet_cmds1 - fleet_cmds0, 0.8 * genuine1);

  // Both refused every kind, each under its own reason: at least 90 % (a best-effort sample can be
  // lost on a loaded host), never more than was sent of that kind (no genuine sample refused, no
  // kind counted under another reason).
  for (const Mpc* m : {&single, &fleet}) {
    for (const char* r : kReasons) {
      const double got = m->rejected(r);
      SCOPED_TRACE(m->what + " reason=" + r);
      EXPECT_GE(got, 0.9 * sent[r]) << "sent " << sent[r];
      EXPECT_LE(got, sent[r]);
    }
    RecordProperty(m->what, "nonfinite " + std::to_string(m->rejected("nonfinite")) + ", range " +
                                std::to_string(m->rejected("range")) + ", future " + std::to_string(m->rejected("future")) +
                                ", order " + std::to_string(m->rejected("order")) + ", stale " +
                                std::to_string(m->rejected("stale")));
  }
  EXPECT_TRUE(single.process->running()) << single.process->output();
  EXPECT_TRUE(fleet.process->running()) << fleet.process->output();
}

}  // namespace
