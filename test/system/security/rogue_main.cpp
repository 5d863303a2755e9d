// edgefly-sec-rogue: test tool for the DDS Security tests (test/system/security). Plays an attacker
// on the vehicle's network: publishes a dangerous but well-formed MpcCommand (hover thrust, 0.5 rad
// roll) on rt/<ns>/mpc/command, or a RollPitchYawrateThrust straight to the vehicle (or nothing:
// inject=none), and listens to the odometry. At exit it prints one line the tests parse:
//   rogue summary: inject=K writer=created|denied|none odometry_matched=N odometry_received=N writer_matched=M sent=S
// (the _matched values are the most peers matched at once during the run). The same invocation is
// pointed first at a loop that must let it in (the positive control) and then at the secure loop.
// Run it without security (unauthenticated), with another CA's material, or as the "rogue" identity
// (valid certificate, permissions without the command topics): when its writer cannot be created it
// keeps listening to the end, prints the summary with writer=denied and exits 1.
#include "edgefly/common/app.hpp"
#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"

#include <edgefly/msg/MpcCommandPubSubTypes.h>
#include <mav_msgs/msg/RollPitchYawrateThrustPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>

#include <atomic>
#include <iostream>
#include <memory>

namespace {

struct Config {
  std::string inject = "mpc_command";  // which topic to attack
  std::string controller_id = "ROGUE";
  double rate_hz = 50.0;
  double roll_rad = 0.5;               // a tilt that would throw the vehicle sideways
  void bind(edgefly::params::Table& t) {
    t.add("inject", &inject, "topic to inject: mpc_command (rt/<ns>/mpc/command), vehicle_command "
          "(rt/<ns>/command/roll_pitch_yawrate_thrust) or none (only listen)", {"mpc_command", "vehicle_command", "none"});
    t.add("controller_id", &controller_id, "controller_id carried by the injected MpcCommand");
    t.add("rate_hz", &rate_hz, "injection rate", 1.0, 1000.0);
    t.add("roll_rad", &roll_rad, "roll of the injected command", -1.0, 1.0);
  }
};

constexpr int kPlanSteps = 100;        // like the MPC: N = 100 at 10 ms covers a second
constexpr double kPlanDt_s = 0.01;

void run(edgefly::app::Context& ctx, const Config& config) {
  namespace dds = edgefly::dds;
  namespace convert = edgefly::convert;
  using edgefly::TimeNs;
  auto& p = ctx.participant();
  std::atomic<std::int64_t> last_odom_stamp_ns{0};
  std::atomic<std::uint64_t> odom_received{0};
  dds::Reader<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType> odom_reader(
      p, ctx.topic("odometry"), dds::Qos::state(), [&](const nav_msgs::msg::Odometry& m, const dds::SampleMeta&) {
        odom_received.fetch_add(1);
        last_odom_stamp_ns.store(static_cast<std::int64_t>(m.header().stamp().sec()) * 1000000000LL +
                                 m.header().stamp().nanosec());
      });
  std::unique_ptr<dds::Writer<edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType>> mpc_writer;
  std::unique_ptr<dds::Writer<mav_msgs::msg::RollPitchYawrateThrust, mav_msgs::msg::RollPitchYawrateThrustPubSubType>>
      vehicle_writer;
  const std::string target = config.inject == "mpc_command"       ? ctx.topic("mpc/command")
                             : config.inject == "vehicle_command" ? ctx.topic("command/roll_pitch_yawrate_thrust")
                                                                  : std::string("nothing");
  // A writer the permissions refuse is an outcome to report, not the end of the run: the reader
  // above keeps listening, so the summary shows what this identity may still do.
  std::string denied;
  try {
    if (config.inject == "mpc_command")
      mpc_writer = std::make_unique<decltype(mpc_writer)::element_type>(p, target, dds::Qos::command());
    else if (config.inject == "vehicle_command")
      vehicle_writer = std::make_unique<decltype(vehicle_writer)::element_type>(p, target, dds::Qos::state());
  } catch (const std::runtime_error& e) {
    denied = e.what();
    ctx.log().error("{}; listening only", denied);
  }
  ctx.log().info("injecting {} at {} Hz as '{}'", denied.empty() ? target : "nothing (writer denied)", config.rate_hz,
                 config.controller_id);

  edgefly::msg::MpcCommand cmd;
  cmd.controller_id(config.controller_id);
  cmd.header().frame_id("world");
  cmd.dt_s(kPlanDt_s);
  cmd.plan().resize(kPlanSteps);
  for (auto& s : cmd.plan()) {
    s.thrust_mps2(edgefly::kGravity_mps2);
    s.roll_rad(config.roll_rad);
    s.pitch_rad(0.0);
    s.yaw_rate_rad_s(0.0);
  }
  cmd.cost(NAN);
  mav_msgs::msg::RollPitchYawrateThrust direct;
  direct.roll(config.roll_rad);
  direct.thrust().z(1.5 * edgefly::kGravity_mps2);  // [N] about hover for the 1.5 kg Firefly

  std::uint64_t sent = 0, seq = 0;
  int matched = 0, odom_matched = 0;
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / config.rate_hz));
  while (!ctx.sleep_or_shutdown(period)) {
    const TimeNs now = edgefly::now_wall_ns();
    odom_matched = std::max(odom_matched, odom_reader.matched());
    if (mpc_writer) {
      const std::int64_t odom = last_odom_stamp_ns.load();
      cmd.seq(++seq);
      cmd.odom_stamp(convert::to_msg_time(odom > 0 ? odom : now));
      cmd.odom_receive_stamp(convert::to_msg_time(now));
      cmd.solve_start_stamp(convert::to_msg_time(now));
      cmd.solve_end_stamp(convert::to_msg_time(now));
      cmd.send_stamp(convert::to_msg_time(now));
      cmd.plan_start_stamp(convert::to_msg_time(odom > 0 ? odom : now));
      cmd.header().stamp(cmd.send_stamp());
      if (mpc_writer->write(cmd)) ++sent;
      matched = std::max(matched, mpc_writer->matched());
    } else if (vehicle_writer) {
      direct.header().stamp(convert::to_msg_time(now));
      if (vehicle_writer->write(direct)) ++sent;
      matched = std::max(matched, vehicle_writer->matched());
    }
  }
  const char* writer = !denied.empty() ? "denied" : (mpc_writer || vehicle_writer) ? "created" : "none";
  std::cout << "rogue summary: inject=" << config.inject << " writer=" << writer << " odometry_matched=" << odom_matched
            << " odometry_received=" << odom_received.load() << " writer_matched=" << matched << " sent=" << sent
            << std::endl;
  if (!denied.empty()) throw std::runtime_error(denied);  // exit 1, the same line as at creation
}

}  // namespace

int main(int argc, char** argv) {
  Config config;
  return edgefly::app::run(
      argc, argv, {"edgefly-sec-rogue", "Attacker for the DDS Security tests: injects commands, listens", "rogue"},
      [&](edgefly::params::Table& t, CLI::App&) { config.bind(t); },
      [&](edgefly::app::Context& ctx) { run(ctx, config); });
}
