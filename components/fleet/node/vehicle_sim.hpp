// One vehicle of edgefly-fleet-sim without its DDS endpoints: the simulated multirotor (vehicle
// core), its relay (relay::RelayCycle, the very per-cycle path of edgefly-command-relay) and its
// reference (a phase-shifted copy of the trajectory at its own altitude), with the statistics its
// summary.json reports. FleetSimNode owns the writers, the reader, the lock and the logs, and calls
// on_command() and tick(); tests call them directly and count allocations
// (test/unit/fleet/test_fleet_cycle.cpp: none per cycle).
#pragma once

#include "edgefly/command_relay/relay_cycle.hpp"
#include "edgefly/fleet/deadline_monitor.hpp"
#include "edgefly/fleet/layout.hpp"
#include "edgefly/fleet/series.hpp"
#include "edgefly/recorder/summary.hpp"
#include "edgefly/reference_generator/reference_params.hpp"
#include "edgefly/reference_generator/trajectory.hpp"
#include "edgefly/state_publisher/vehicle.hpp"

#include <geometry_msgs/msg/PoseStamped.h>
#include <nav_msgs/msg/Odometry.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectory.h>

#include <optional>
#include <set>
#include <string>
#include <vector>

namespace edgefly::fleet {

/// What every vehicle of the process shares (from FleetSimConfig).
struct VehicleSimSettings {
  relay::Params relay;
  double period_s = 0.01;           // odometry (= relay, = pacing) period
  double start_delay_s = 0.5;       // trajectory clock starts this long after the relay first reaches NOMINAL
  double preview_dt_s = 0.01;       // reference preview spacing
  int preview_count = 150;          // reference preview samples
  double settle_s = 1.0;            // "after ramp" tracking statistics start this long after the ramp-in
  double stats_warmup_s = 1.0;      // timing statistics start this long after the first command
  bool tracking_csv = true;
  bool setpoint = false;            // fill setpoint_msg() on reference ticks
  std::size_t capacity = 0;         // samples each statistics series keeps (the run's expected length)
  TimeNs (*clock_ns)() = nullptr;   // stamps the odometry after the physics step (default: now_wall_ns;
                                    // a test runs the fleet on its own clock)
};

class VehicleSim {
 public:
  /// trajectory: this vehicle's (altitude already offset); sim: its (spawn, seeds). Throws what the
  /// cores throw for invalid parameters.
  VehicleSim(const VehicleSlot& where, const reference::Params& trajectory, const vehicle::VehicleParams& vehicle,
             const vehicle::SimParams& sim, const VehicleSimSettings& settings);

  /// An MPC command received at now_ns. The relay's verdict; when it is timed, timing_msg() holds
  /// the LoopTiming to publish (the MPC's delay compensation feeds on it).
  const relay::CommandResult& on_command(const edgefly::msg::MpcCommand& m, TimeNs now_ns);

  /// What one tick did (the caller logs and publishes).
  struct Tick {
    bool state_changed = false;
    relay::RelayState from = relay::RelayState::kWait, to = relay::RelayState::kWait;
  };
  /// One control period at now_ns: relay output -> vehicle physics -> odometry (odometry_msg(), also
  /// to the relay), the reference preview when with_reference (reference_msg(), setpoint_msg()), the
  /// tracking error, the relay status when with_status (status_msg()).
  Tick tick(TimeNs now_ns, bool with_reference, bool with_status);

  const nav_msgs::msg::Odometry& odometry_msg() const { return odom_msg_; }
  const trajectory_msgs::msg::MultiDOFJointTrajectory& reference_msg() const { return ref_msg_; }
  const geometry_msgs::msg::PoseStamped& setpoint_msg() const { return setpoint_msg_; }
  const edgefly::msg::RelayStatus& status_msg() const { return relay_.status_msg(); }
  const edgefly::msg::LoopTiming& timing_msg() const { return relay_.timing_msg(); }
  const mav_msgs::msg::RollPitchYawrateThrust& attitude_msg() const { return relay_.attitude_msg(); }
  const MpcCommand& command() const { return relay_.command(); }

  /// End of the run at end_ns: closes the deadline accounting and the statistics window.
  void finish(TimeNs end_ns);

  const VehicleSlot& where() const { return where_; }
  const reference::Params& trajectory_params() const { return trajectory_params_; }
  const relay::Relay& relay() const { return relay_.relay(); }
  const vehicle::Vehicle& vehicle() const { return vehicle_; }
  const DeadlineMonitor& deadline() const { return deadline_; }

  // The statistics summary.json reports (read after finish()).
  struct Track {
    double t_s;
    Eigen::Vector3d p, ref;
  };
  std::vector<std::string> state_sequence{"WAIT"};
  std::uint64_t timed = 0, complete = 0, cmd_rejected_by_vehicle = 0;
  std::set<std::string> controllers;
  Series rtt, exec, ttre, tter, solve, err, err_after;
  std::vector<Track> track;
  recorder::GapStats gap;  // between accepted commands in the statistics window
  double window_s = 0.0;  // [s] length of the statistics window (first command + warm-up .. end)

 private:
  bool in_window(TimeNs now_ns) const;
  /// The reference at t_ns, this vehicle's copy (rotated); before the trajectory clock runs, the start.
  ReferenceSample reference_at(TimeNs t_ns, TimeNs t0_ns) const;

  VehicleSlot where_;
  VehicleSimSettings settings_;
  reference::Params trajectory_params_;
  reference::Trajectory trajectory_;
  vehicle::Vehicle vehicle_;
  relay::RelayCycle relay_;
  DeadlineMonitor deadline_;
  Eigen::Vector2d centre_xy_;
  bool rotate_yaw_ = false;
  TimeNs period_ns_;
  std::string child_frame_id_;        // <ns>/base_link, built once
  const std::string frame_id_ = "world";

  std::optional<TimeNs> t0_ns_;       // trajectory clock start (wall)
  std::optional<TimeNs> first_command_ns_;
  std::optional<TimeNs> last_accepted_ns_;
  relay::RelayState last_state_ = relay::RelayState::kWait;

  ReferencePreview preview_;
  nav_msgs::msg::Odometry odom_msg_;
  trajectory_msgs::msg::MultiDOFJointTrajectory ref_msg_;
  geometry_msgs::msg::PoseStamped setpoint_msg_;
};

}  // namespace edgefly::fleet
