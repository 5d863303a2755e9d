// edgefly-mpc-fleet: N vehicles' MPCs in one edge process. One DDS participant; per vehicle the
// topics of edgefly-mpc under its namespace (odometry, reference, relay/loop_timing in;
// mpc/command, mpc/diagnostics out) and its own mpc::Controller. Solves run on worker threads:
// one dedicated thread per vehicle (workers = 0) or a pool of W threads serving an
// earliest-deadline-first queue, optionally pinned and prioritised (sched.*).
#pragma once

#include "edgefly/common/app.hpp"
#include "edgefly/fleet/layout.hpp"
#include "edgefly/fleet/scheduling.hpp"
#include "edgefly/mpc/controller.hpp"

#include <memory>
#include <string>

namespace edgefly::fleet {

struct MpcFleetConfig {
  LayoutParams fleet;
  SchedParams sched;
  mpc::Params mpc;                         // the same keys as edgefly-mpc (docs/mpc.md)
  int workers = 0;                         // 0 = one thread per vehicle; W = pool of W (EDF queue)
  std::string controller_id = "mpc-a";
  double rate_hz = 100.0;                  // max solve rate per vehicle (solves triggered by odometry)
  double max_odom_age_s = 0.5;             // stale odometry on the edge clock (0 = off)
  std::string delay_source = "feedback";   // feedback | odom_age | fixed (as edgefly-mpc)
  double fixed_delay_s = 0.0;
  bool diagnostics = true;                 // publish mpc/diagnostics per vehicle
  double health_timeout_s = 1.0;
  double stats_warmup_s = 1.0;             // statistics skip this long after a vehicle's first solve
  std::string output_json;                 // per-vehicle statistics written here at exit ("" = none)
  void bind(params::Table& t);
};

class MpcFleet {
 public:
  MpcFleet(app::Context& ctx, const MpcFleetConfig& config);
  ~MpcFleet();
  void run();  // until shutdown; then writes output_json

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgefly::fleet
