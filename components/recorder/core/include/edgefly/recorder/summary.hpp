// The summary.json figures every verdict reads beside the timing statistics: tracking error after
// settle, the complete-chain fraction and the longest command gap. Pure functions, computed once
// here for every writer of a summary (edgefly-recorder, edgefly-fleet-sim), each with the count of
// what it is over: an empty set gives NaN (written as null), never 0.
#pragma once

#include "edgefly/common/types.hpp"
#include "edgefly/common/stats.hpp"

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace edgefly::recorder {

/// Tracking error of one odometry sample against the reference at its stamp.
struct TrackingPoint {
  TimeNs t_ns = 0;                                  // odometry stamp
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();    // [m] vehicle position, world
  Eigen::Vector3d ref_W = Eigen::Vector3d::Zero();  // [m] reference position at t_ns
  double error_m = 0.0;                             // |ref_W - p_W|
  bool after_settle = false;                        // at least settle_s after the first reference
};

struct Tracking {
  std::vector<TrackingPoint> points;  // in odometry order; samples without a reference are left out
  stats::Stats error_m;                      // over every point
  stats::Stats error_after_settle_m;         // over the points after settle (the verdicts' "after ramp")
};

/// The reference at an odometry stamp is the first reference grid point at or after it, if that is
/// at most max_lead_ns later (else the sample has no reference and is left out). A point is after
/// settle when its stamp is at least settle_s after first_ref_ns; first_ref_ns == 0 means no
/// reference arrived (then no point is).
Tracking tracking_errors(const std::vector<std::pair<TimeNs, Eigen::Vector3d>>& odom,
                         const std::map<TimeNs, Eigen::Vector3d>& ref, TimeNs first_ref_ns, double settle_s,
                         TimeNs max_lead_ns);

/// A command's timing chain (Eq. 3) is complete when all four legs were measured (finite).
bool chain_complete(double t_ttre_ms, double t_exec_ms, double t_tter_ms, double rtt_ms);

struct ChainStats {
  std::size_t commands = 0;  // commands the fraction is over
  std::size_t complete = 0;  // of those, with a complete timing chain
  double fraction = stats::kNoValue;  // complete / commands; NaN with no command
};

/// complete must not exceed commands (std::invalid_argument).
ChainStats chain_fraction(std::size_t commands, std::size_t complete);
/// A command is (controller id, seq): the commands seen, and those whose timing chain was complete
/// (a complete chain of a command never seen does not count).
using CommandKey = std::pair<std::string, std::uint64_t>;
ChainStats chain_fraction(const std::set<CommandKey>& seen, const std::set<CommandKey>& complete);

struct GapStats {
  std::size_t intervals = 0;  // gaps between consecutive commands the max is over
  double max_ms = stats::kNoValue;   // the longest; NaN with no interval (fewer than two commands)
  /// Folds one gap in; a NaN or negative gap (a clock stepped back) is refused: returns false.
  bool add(double gap_ms);
};

/// The longest interval between consecutive stamps, in stamp order (arrival order may differ).
GapStats max_gap(std::vector<TimeNs> stamps_ns);

}  // namespace edgefly::recorder
