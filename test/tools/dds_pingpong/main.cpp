// edgefly-dds-pingpong: the Fast DDS floor of the loop's transport. Two processes (a forked echo
// child and the pinger) exchange the loop's own messages with the loop's own QoS through edgefly's
// DDS wrapper: nav_msgs/Odometry out (Qos::state), an MpcCommand with a 100-step plan back
// (Qos::command), the reply written from the reader's callback as the MPC does. No solver, no relay:
// what is left of T_ttre + T_tter is Fast DDS. Prints the two hops and the round trip (median / p99
// in microseconds) and JSON with --json; run it in the same window as edgefly-udp-pingpong.
#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"
#include "edgefly/common/dds.hpp"
#include "edgefly/common/stats.hpp"

#include <edgefly/msg/MpcCommandPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>

#include <CLI/CLI.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

namespace {
using OdomWriter = edgefly::dds::Writer<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>;
using OdomReader = edgefly::dds::Reader<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>;
using CmdWriter = edgefly::dds::Writer<edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType>;
using CmdReader = edgefly::dds::Reader<edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType>;
using edgefly::stats::percentile;

// The echo: answers every odometry sample with a command carrying its stamp, from the callback.
// A passive reader of both topics, as the recorder is: it adds a destination to every write and a
// process that wakes with every sample (--listeners).
[[noreturn]] void listen(const edgefly::dds::ParticipantOptions& options, int nice_value) {
  if (nice_value != 0 && setpriority(PRIO_PROCESS, 0, nice_value) != 0) std::perror("setpriority");
  edgefly::dds::Participant p(options, "edgefly-dds-pingpong-listener");
  OdomReader odom(p, "rt/pingpong/odometry", edgefly::dds::Qos::state(), nullptr);  // takes, does nothing
  CmdReader cmd(p, "rt/pingpong/command", edgefly::dds::Qos::command(), nullptr);
  for (;;) pause();
}

[[noreturn]] void echo(const edgefly::dds::ParticipantOptions& options, int plan_steps) {
  edgefly::dds::Participant p(options, "edgefly-dds-pingpong-echo");
  CmdWriter out(p, "rt/pingpong/command", edgefly::dds::Qos::command());
  edgefly::msg::MpcCommand cmd;
  cmd.controller_id("pingpong");
  cmd.plan().resize(static_cast<std::size_t>(plan_steps));
  cmd.dt_s(0.01);
  OdomReader in(p, "rt/pingpong/odometry", edgefly::dds::Qos::state(),
                [&](const nav_msgs::msg::Odometry& m, const edgefly::dds::SampleMeta&) {  // one listener thread
                  cmd.odom_stamp(m.header().stamp());
                  cmd.odom_receive_stamp(edgefly::convert::to_msg_time(edgefly::now_wall_ns()));
                  cmd.send_stamp(edgefly::convert::to_msg_time(edgefly::now_wall_ns()));
                  out.write(cmd);
                });
  for (;;) pause();  // until the parent's SIGTERM
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Fast DDS ping-pong with the loop's messages and QoS (the transport floor)", "edgefly-dds-pingpong"};
  int samples = 3000, plan_steps = 100, listeners = 0, listener_nice = 0;
  double rate_hz = 100.0;
  std::string json;
  edgefly::dds::ParticipantOptions options;
  options.domain_id = 93;
  options.transport = "udp";
  options.discovery = "simple";
  options.interfaces = "127.0.0.1";
  app.add_option("--samples", samples, "round trips to measure")->check(CLI::Range(10, 10000000));
  app.add_option("--rate", rate_hz, "round trips per second")->check(CLI::Range(1.0, 10000.0));
  app.add_option("--plan-steps", plan_steps, "steps in the reply's plan (the MPC's horizon)")->check(CLI::Range(1, 400));
  app.add_option("--domain-id", options.domain_id, "DDS domain (away from the loop's)")->check(CLI::Range(0, 232));
  app.add_option("--transport", options.transport, "default, shm+udp or udp (the loopback flights use udp)")
      ->check(CLI::IsMember({"default", "shm+udp", "udp"}));
  app.add_option("--listeners", listeners, "extra processes reading both topics and doing nothing (a recorder)")
      ->check(CLI::Range(0, 8));
  app.add_option("--listener-nice", listener_nice, "nice value of the listeners (a recorder run below the loop)")
      ->check(CLI::Range(-20, 19));
  app.add_option("--json", json, "write the figures as JSON to this file");
  CLI11_PARSE(app, argc, argv);

  std::vector<pid_t> children;
  for (int k = 0; k <= listeners; ++k) {
    const pid_t pid = fork();
    if (pid < 0) {
      std::perror("fork");
      return 1;
    }
    if (pid == 0) {
      if (k == 0) echo(options, plan_steps);
      listen(options, listener_nice);
    }
    children.push_back(pid);
  }

  int rc = 0;
  {
    edgefly::dds::Participant p(options, "edgefly-dds-pingpong");
    OdomWriter out(p, "rt/pingpong/odometry", edgefly::dds::Qos::state());
    std::mutex mutex;
    std::vector<double> rtt_us, out_us, back_us;
    rtt_us.reserve(static_cast<std::size_t>(samples));
    out_us.reserve(static_cast<std::size_t>(samples));
    back_us.reserve(static_cast<std::size_t>(samples));
    std::atomic<int> received{0};
    CmdReader in(p, "rt/pingpong/command", edgefly::dds::Qos::command(),
                 [&](const edgefly::msg::MpcCommand& m, const edgefly::dds::SampleMeta&) {
                   const edgefly::TimeNs now = edgefly::now_wall_ns();
                   const edgefly::TimeNs sent = edgefly::convert::from_msg_time(m.odom_stamp());
                   std::lock_guard<std::mutex> lock(mutex);
                   rtt_us.push_back(static_cast<double>(now - sent) * 1e-3);
                   out_us.push_back(static_cast<double>(edgefly::convert::from_msg_time(m.odom_receive_stamp()) - sent) * 1e-3);
                   back_us.push_back(static_cast<double>(now - edgefly::convert::from_msg_time(m.send_stamp())) * 1e-3);
                   received.fetch_add(1);
                 });
    if (!out.wait_for_matched(1 + listeners, std::chrono::seconds(10)) || !in.wait_for_matched(1, std::chrono::seconds(10))) {
      std::fprintf(stderr, "edgefly-dds-pingpong: the echo did not match within 10 s (domain %d)\n", options.domain_id);
      rc = 1;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // both directions settled
      nav_msgs::msg::Odometry odom;
      odom.header().frame_id("world");
      odom.child_frame_id("base_link");
      const auto period = std::chrono::nanoseconds(static_cast<long long>(1e9 / rate_hz));
      auto next = std::chrono::steady_clock::now();
      for (int i = 0; i < samples; ++i) {
        next += period;
        odom.header().stamp(edgefly::convert::to_msg_time(edgefly::now_wall_ns()));
        out.write(odom);
        std::this_thread::sleep_until(next);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the last replies
      std::lock_guard<std::mutex> lock(mutex);
      const int lost = samples - received.load();
      if (rtt_us.empty()) {  // no round trip: no latency figure (and none is written as 0)
        std::fprintf(stderr, "edgefly-dds-pingpong: none of %d odometry samples came back (the echo matched; is it alive?)\n",
                     samples);
        rc = 1;
      } else {
        const double rtt_med = percentile(rtt_us, 0.5), rtt_p99 = percentile(rtt_us, 0.99);
        const double out_med = percentile(out_us, 0.5), back_med = percentile(back_us, 0.5);
        std::printf("Fast DDS ping-pong (%s, Odometry out, MpcCommand with %d steps back, %d listener(s)), %d round trips "
                    "at %.0f Hz:\n", options.transport.c_str(), plan_steps, listeners, samples, rate_hz);
        std::printf("  out (odometry) median %.1f us, p99 %.1f us\n", out_med, percentile(out_us, 0.99));
        std::printf("  back (command) median %.1f us, p99 %.1f us\n", back_med, percentile(back_us, 0.99));
        std::printf("  round trip median %.1f us, p99 %.1f us, max %.1f us, lost %d\n", rtt_med, rtt_p99,
                    percentile(rtt_us, 1.0), lost);
        if (!json.empty()) {
          std::ofstream f(json);
          f << "{\"transport\": \"" << options.transport << "\", \"plan_steps\": " << plan_steps
            << ", \"listeners\": " << listeners
            << ", \"samples\": " << samples << ", \"lost\": " << lost << ", \"median_us\": " << rtt_med
            << ", \"p99_us\": " << rtt_p99 << ", \"out_median_us\": " << out_med << ", \"back_median_us\": " << back_med
            << ", \"hops_median_sum_us\": " << out_med + back_med << "}\n";
        }
      }
    }
  }
  for (const pid_t pid : children) {
    kill(pid, SIGTERM);
    waitpid(pid, nullptr, 0);
  }
  return rc;
}
