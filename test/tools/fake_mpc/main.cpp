// edgefly-fake-mpc: TEST ONLY. Stands in for the edge MPC so the robot side can be tested alone: on
// every odometry sample it sends a 100-step hover plan toward a hold point, computed by a PD law
// (not an optimiser), with the same stamps a real MPC sends. After --silent-after seconds it stops
// sending (the process keeps running), which is what the relay's failsafe must handle; it logs that
// moment once, on the wall clock (fault_wall_ns=...), for the test to time the failsafe from.
#include "edgefly/common/app.hpp"
#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"

#include <edgefly/msg/MpcCommandPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

namespace {
struct Config {
  std::vector<double> hold_p_W{0.0, 0.0, 2.0};
  double silent_after_s = 0.0;  // 0 = never
  double kp_z = 4.0, kd_z = 3.0, kp_xy = 1.5, kd_xy = 2.0;
  void bind(edgefly::params::Table& t) {
    t.add("hold_p_W", &hold_p_W, "hold point [m]", 3);
    t.add("silent_after_s", &silent_after_s, "stop sending commands after this many seconds (0 = never)", 0.0, 1e6);
    t.add("kp_z", &kp_z, "altitude P gain [1/s^2]", 0.0, 100.0);
    t.add("kd_z", &kd_z, "altitude D gain [1/s]", 0.0, 100.0);
    t.add("kp_xy", &kp_xy, "horizontal P gain [1/s^2]", 0.0, 100.0);
    t.add("kd_xy", &kd_xy, "horizontal D gain [1/s]", 0.0, 100.0);
  }
};
}  // namespace

int main(int argc, char** argv) {
  Config config;
  return edgefly::app::run(
      argc, argv, {"edgefly-fake-mpc", "TEST ONLY: sends PD hover plans in place of the MPC", "mpc"},
      [&](edgefly::params::Table& t, CLI::App&) { config.bind(t); },
      [&](edgefly::app::Context& ctx) {
        namespace dds = edgefly::dds;
        namespace convert = edgefly::convert;
        namespace msg = edgefly::msg;
        using edgefly::OdometrySample;
        using edgefly::TimeNs;
        using edgefly::kGravity_mps2;
        using edgefly::now_wall_ns;
        using edgefly::host_id;
        using edgefly::euler_zyx_rad;
        namespace metrics = edgefly::metrics;
        dds::Writer<msg::MpcCommand, msg::MpcCommandPubSubType> writer(ctx.participant(), ctx.topic("mpc/command"),
                                                                       dds::Qos::command());
        msg::MpcCommand cmd;
        cmd.controller_id("fake-mpc");
        cmd.edge_host_id(host_id());
        cmd.dt_s(0.01);
        cmd.plan().resize(100);
        std::uint64_t seq = 0;
        const Eigen::Vector3d hold(config.hold_p_W[0], config.hold_p_W[1], config.hold_p_W[2]);
        std::mutex mutex;
        std::atomic<bool> silent{false};
        dds::Reader<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType> reader(
            ctx.participant(), ctx.topic("odometry"), dds::Qos::state(),
            [&](const nav_msgs::msg::Odometry& m, const dds::SampleMeta&) {
              if (config.silent_after_s > 0 && ctx.elapsed_s() > config.silent_after_s) {
                if (!silent.exchange(true)) {
                  std::lock_guard<std::mutex> lock(mutex);
                  ctx.log().info("TEST falling silent after command {} (fault_wall_ns={})", seq, now_wall_ns());
                }
                return;
              }
              OdometrySample s;
              if (!convert::from_msg(m, s)) return;
              const TimeNs receive = now_wall_ns();
              const Eigen::Vector3d e = hold - s.p_W;
              const double yaw = euler_zyx_rad(s.q_W_B).z();
              const double ax = config.kp_xy * e.x() - config.kd_xy * s.v_W.x();
              const double ay = config.kp_xy * e.y() - config.kd_xy * s.v_W.y();
              const double az = config.kp_z * e.z() - config.kd_z * s.v_W.z();
              // Small-angle inversion in the yaw frame: pitch tilts toward +x, roll toward -y.
              const double cx = std::cos(yaw) * ax + std::sin(yaw) * ay;
              const double cy = -std::sin(yaw) * ax + std::cos(yaw) * ay;
              const double thrust = std::clamp(kGravity_mps2 + az, 3.0, 15.0);
              const double pitch = std::clamp(cx / kGravity_mps2, -0.3, 0.3);
              const double roll = std::clamp(-cy / kGravity_mps2, -0.3, 0.3);
              std::lock_guard<std::mutex> lock(mutex);
              for (auto& p : cmd.plan()) {
                p.thrust_mps2(thrust);
                p.roll_rad(roll);
                p.pitch_rad(pitch);
                p.yaw_rate_rad_s(0.0);
              }
              cmd.seq(++seq);
              cmd.odom_stamp(m.header().stamp());
              cmd.plan_start_stamp(m.header().stamp());
              cmd.odom_receive_stamp(convert::to_msg_time(receive));
              cmd.solve_start_stamp(convert::to_msg_time(receive));
              cmd.solve_end_stamp(convert::to_msg_time(receive));
              const TimeNs send = now_wall_ns();
              cmd.send_stamp(convert::to_msg_time(send));
              cmd.header().stamp(cmd.send_stamp());
              writer.write(cmd);
            });
        ctx.serve_http([] { return metrics::Health{}; });
        ctx.log().info("TEST fake MPC: hover plans toward ({}, {}, {}){}", hold.x(), hold.y(), hold.z(),
                       config.silent_after_s > 0 ? fmt::format(", silent after {} s", config.silent_after_s) : "");
        ctx.wait_for_shutdown();
      });
}
