// libFuzzer target: the relay's message validation and state machine (relay::CommandValidator via
// Relay::on_command, Relay::on_odometry, Relay::tick) on a random timeline of random plans, stamps,
// odometry and ticks. Properties, checked after every step (std::abort on violation):
//   - what goes to the vehicle is finite and within the vehicle.* limits (or the idle zero output;
//     thrust may be below thrust_min while it is rate limited up from idle);
//   - a command is accepted only if CommandValidator alone also accepts it, and never with a
//     non-finite or out-of-range plan step;
//   - counters add up: accepted + rejected == commands offered.
#include "edgefly/command_relay/relay.hpp"

#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>

namespace {

using edgefly::TimeNs;
namespace relay = edgefly::relay;

double pick_double(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return -std::numeric_limits<double>::infinity();
    case 3: return in.ConsumeFloatingPoint<double>();
    default: return in.ConsumeFloatingPointInRange<double>(-30.0, 30.0);
  }
}

TimeNs pick_stamp(FuzzedDataProvider& in, TimeNs now) {
  switch (in.ConsumeIntegralInRange<int>(0, 4)) {
    case 0: {  // anything builtin_interfaces/Time can carry: int32 seconds, nanoseconds < 1e9
      const auto sec = in.ConsumeIntegral<std::int32_t>();
      return static_cast<TimeNs>(sec) * 1'000'000'000LL + in.ConsumeIntegralInRange<TimeNs>(0, 999'999'999);
    }
    case 1: return now + in.ConsumeIntegralInRange<TimeNs>(-2'000'000'000, 2'000'000'000);
    default: return now - in.ConsumeIntegralInRange<TimeNs>(0, 300'000'000);
  }
}

void check_output(const relay::Relay& r, const edgefly::AttitudeThrustCommand& out) {
  const auto& v = r.params().vehicle;
  if (!std::isfinite(out.roll_rad) || !std::isfinite(out.pitch_rad) || !std::isfinite(out.yaw_rate_rad_s) ||
      !std::isfinite(out.thrust_n))
    std::abort();
  const bool idle = r.state() == relay::RelayState::kWait || r.state() == relay::RelayState::kDisarmed;
  if (idle) {
    if (out.thrust_n != 0.0) std::abort();
    return;
  }
  const double eps = 1e-9;
  if (std::fabs(out.roll_rad) > v.max_tilt_rad + eps || std::fabs(out.pitch_rad) > v.max_tilt_rad + eps ||
      std::fabs(out.yaw_rate_rad_s) > v.max_yaw_rate_rad_s + eps ||
      out.thrust_n < 0.0 || out.thrust_n > v.thrust_max_mps2 * v.mass_kg + 1e-6)
    std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  relay::Params params;
  relay::Relay r(params, 42);
  // A shadow validator with the relay's limits, fed only what the relay accepted.
  relay::ValidationLimits limits;
  limits.max_age_ns = std::llround(params.validation.max_age_s * 1e9);
  limits.dt_min_s = params.validation.dt_min_s;
  limits.dt_max_s = params.validation.dt_max_s;
  limits.max_plan_steps = params.validation.max_plan_steps;
  limits.early_tolerance_ns = std::llround(params.validation.early_tolerance_s * 1e9);
  limits.inputs = {params.vehicle.thrust_min_mps2, params.vehicle.thrust_max_mps2, params.vehicle.max_tilt_rad,
                   params.vehicle.max_yaw_rate_rad_s, params.vehicle.thrust_rate_mps3, params.vehicle.tilt_rate_rad_s};
  relay::CommandValidator shadow(limits);

  TimeNs now = 1'700'000'000'000'000'000LL;
  std::uint64_t offered = 0;
  while (in.remaining_bytes() > 0) {
    switch (in.ConsumeIntegralInRange<int>(0, 3)) {
      case 0: {  // a command
        edgefly::MpcCommand c;
        c.controller_id = in.ConsumeBool() ? "mpc-a" : (in.ConsumeBool() ? "mpc-b" : in.ConsumeRandomLengthString(8));
        c.seq = in.ConsumeIntegralInRange<std::uint64_t>(0, 40);
        c.odom_stamp_ns = pick_stamp(in, now);
        c.plan_start_ns = in.ConsumeBool() ? c.odom_stamp_ns : pick_stamp(in, now);
        c.odom_receive_ns = pick_stamp(in, now);
        c.solve_start_ns = c.odom_receive_ns;
        c.solve_end_ns = c.odom_receive_ns + in.ConsumeIntegralInRange<TimeNs>(0, 5'000'000);
        c.send_ns = c.solve_end_ns;
        c.dt_s = in.ConsumeBool() ? 0.01 : pick_double(in);
        c.delay_compensation_s = in.ConsumeBool() ? 0.0 : pick_double(in);
        c.status = in.ConsumeIntegralInRange<std::uint8_t>(0, 3);
        c.cost = pick_double(in);
        const std::size_t n = in.ConsumeIntegralInRange<std::size_t>(0, 420);
        const bool sane = in.ConsumeBool();
        c.plan.resize(n);
        for (auto& u : c.plan) {
          if (sane && in.ConsumeIntegralInRange<int>(0, 15) != 0) {
            u = {9.81 + in.ConsumeFloatingPointInRange<double>(-3, 3), in.ConsumeFloatingPointInRange<double>(-0.5, 0.5),
                 in.ConsumeFloatingPointInRange<double>(-0.5, 0.5), in.ConsumeFloatingPointInRange<double>(-1, 1)};
          } else {
            u = {pick_double(in), pick_double(in), pick_double(in), pick_double(in)};
          }
        }
        const bool shadow_ok = shadow.check(c, now).accepted();
        const auto res = r.on_command(c, now);
        ++offered;
        if (res.verdict.accepted() != shadow_ok) std::abort();
        if (res.verdict.accepted()) {
          shadow.accept(c);
          for (const auto& u : c.plan)
            if (!std::isfinite(u.thrust_mps2) || !std::isfinite(u.roll_rad) || !std::isfinite(u.pitch_rad) ||
                !std::isfinite(u.yaw_rate_rad_s) || u.thrust_mps2 > params.vehicle.thrust_max_mps2 ||
                std::fabs(u.roll_rad) > params.vehicle.max_tilt_rad)
              std::abort();
        }
        break;
      }
      case 1: {  // odometry
        edgefly::OdometrySample o;
        o.stamp_ns = pick_stamp(in, now);
        o.p_W = {pick_double(in), pick_double(in), in.ConsumeFloatingPointInRange<double>(-1, 10)};
        o.v_W = {pick_double(in), pick_double(in), pick_double(in)};
        o.q_W_B = Eigen::Quaterniond(pick_double(in), pick_double(in), pick_double(in), pick_double(in));
        if (in.ConsumeBool()) o.q_W_B.normalize();
        o.w_B = {pick_double(in), pick_double(in), pick_double(in)};
        (void)r.on_odometry(o, now);
        break;
      }
      case 2:
        r.on_reference_point({pick_double(in), pick_double(in), pick_double(in)}, pick_double(in));
        break;
      default: {  // time passes, the relay ticks
        now += in.ConsumeIntegralInRange<TimeNs>(0, 200'000'000);
        check_output(r, r.tick(now));
        break;
      }
    }
  }
  std::uint64_t rejected = 0;
  for (int k = 0; k < relay::kRejectReasons; ++k) rejected += r.counters().rejected_by(static_cast<relay::RejectReason>(k));
  if (r.counters().accepted + rejected != offered) std::abort();
  return 0;
}
