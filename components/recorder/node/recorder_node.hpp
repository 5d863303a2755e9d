// edgefly-recorder: subscribes every topic of one vehicle and writes a run folder — a CSV per
// stream, CPU usage over time, summary.json with the paper's timing chain and tracking error, and
// flight.mcap with every sample as received (for Foxglove and ros2 bag).
#pragma once

#include "edgefly/common/app.hpp"
#include "edgefly/common/types.hpp"

#include "mcap_recording.hpp"

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace edgefly::recorder {

struct RecorderConfig {
  std::string output_dir = "runs/latest";
  double progress_period_s = 1.0;      // terminal progress line period
  double settle_s = 6.0;               // error statistics "after ramp" skip this long after the first reference
  double cpu_rate_hz = 2.0;            // CPU sampling rate
  std::string cpu_processes = "edgefly-mpc";  // comma-separated process names (comm) to sample
  std::string cpu_cgroups;             // comma-separated name=/sys/fs/cgroup/... folders to sample
  double wait_for_data_s = 30.0;       // give up (exit 1) if no odometry arrives within this
  bool exclusive_ownership = false;  // read mpc/command as the relay does under hot standby
  double command_deadline_s = 0.02;  // with exclusive_ownership: the reader's DEADLINE, as the relay's
  std::string odometry_topic = "odometry";  // recorded and scored; ground_truth/odometry: the exact state
  McapConfig mcap;                     // flight.mcap beside the CSVs
  void bind(params::Table& t);
};

class RecorderNode {
 public:
  RecorderNode(app::Context& ctx, const RecorderConfig& config);
  ~RecorderNode();
  /// Blocks until shutdown, printing progress; then writes summary.json.
  void run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgefly::recorder
