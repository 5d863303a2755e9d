// edgefly-mpc-fleet: N vehicles' MPCs in one edge process. One DDS participant; per vehicle the
// topics of edgefly-mpc under its namespace (odometry, reference, relay/loop_timing in;
// mpc/command, mpc/diagnostics out) and its own mpc::MpcCycle: the input gate, controller and
// message conversion of edgefly-mpc itself, with the same per-vehicle metrics. Solves run on worker threads:
// one dedicated thread per vehicle (workers = 0) or a pool of W threads serving an
// earliest-deadline-first queue, optionally pinned and prioritised (sched.*).
#pragma once

#include "edgefly/common/app.hpp"
#include "edgefly/fleet/layout.hpp"
#include "edgefly/fleet/scheduling.hpp"
#include "edgefly/mpc/controller.hpp"
#include "edgefly/mpc/input_gate.hpp"

#include <memory>
#include <string>

namespace edgefly::fleet {

struct MpcFleetConfig {
  LayoutParams fleet;
  SchedParams sched;
  mpc::Params mpc;                         // the same keys as edgefly-mpc (docs/mpc.md)
  mpc::GateParams gate;                    // the input gate, the same keys and checks as edgefly-mpc
  int workers = 0;                         // 0 = one thread per vehicle; W = pool of W (EDF queue)
  std::string controller_id = "mpc-a";
  bool diagnostics = true;                 // publish mpc/diagnostics per vehicle
  double health_timeout_s = 1.0;
  double stats_warmup_s = 1.0;             // statistics skip this long after a vehicle's first solve
  std::string output_json;                 // per-vehicle statistics written here at exit ("" = none)
  void bind(params::Table& t);
};

class MpcFleetNode {
 public:
  MpcFleetNode(app::Context& ctx, const MpcFleetConfig& config);
  ~MpcFleetNode();
  void run();  // until shutdown; then writes output_json

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgefly::fleet
