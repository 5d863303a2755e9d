// Validation of incoming MPC commands, in this order: non-finite, range, stale, order, coverage.
// The first failing check is the reason counted (a late duplicate counts as stale).
#pragma once

#include "edgefly/command_relay/input_limiter.hpp"
#include "edgefly/common/loop_types.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>

namespace edgefly::relay {

enum class RejectReason : std::uint8_t { kStale = 0, kOrder, kNonFinite, kRange, kCoverage };
constexpr int kRejectReasons = 5;
const char* to_string(RejectReason r);

struct ValidationLimits {
  TimeNs max_age_ns = 200'000'000;
  double dt_min_s = 0.001, dt_max_s = 0.1;
  int max_plan_steps = 400;
  TimeNs early_tolerance_ns = 0;
  InputLimits inputs;
};

struct Verdict {
  std::optional<RejectReason> reason;  // nullopt: accepted
  std::string detail;                  // for a rate-limited log line; empty when accepted
  // Coverage failed only because the plan starts later than now + early tolerance: every other check
  // passed. The controller over-estimated the delay; its timing is still measured (see Relay).
  bool early = false;
  bool accepted() const { return !reason.has_value(); }
};

class CommandValidator {
 public:
  explicit CommandValidator(const ValidationLimits& limits) : limits_(limits) {}

  /// Judges `cmd` at robot time now_ns; does not remember it (call accept() for that).
  Verdict check(const MpcCommand& cmd, TimeNs now_ns) const;
  /// Records an accepted command for the order checks.
  void accept(const MpcCommand& cmd);
  void reset();

  /// Whether a plan (start, dt, length) covers now: now in [start - early_tolerance, start + n dt).
  bool covers(TimeNs plan_start_ns, TimeNs dt_ns, std::size_t steps, TimeNs now_ns) const;

 private:
  ValidationLimits limits_;
  std::unordered_map<std::string, std::uint64_t> last_seq_;  // per controller
  std::optional<TimeNs> last_odom_stamp_ns_;                 // over all controllers
};

}  // namespace edgefly::relay
