// One vehicle's MPC cycle (see mpc_cycle.hpp).
#include "edgefly/mpc/mpc_cycle.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"

#include <cmath>
#include <cstdio>

namespace edgefly::mpc {
namespace {

std::string with_label(const std::string& labels, const std::string& extra) {
  return labels.empty() ? extra : labels + "," + extra;
}

bool same(const OdomRejections& a, const OdomRejections& b) {
  return a.nonfinite == b.nonfinite && a.range == b.range && a.future == b.future && a.order == b.order &&
         a.stale == b.stale;
}

}  // namespace

MpcCycle::MpcCycle(const Params& mpc, const GateParams& gate, const CycleOptions& options, metrics::Registry& registry,
                   const std::string& labels)
    : controller_(mpc),
      gate_(gate),
      options_(options),
      // The relay orders commands per controller_id by seq. Starting from the wall clock in
      // microseconds (and +1 per command, at most rate_hz per second) keeps a restarted replica's first
      // command newer than everything its previous life sent, so a restart is accepted without
      // touching the relay.
      seq_(static_cast<std::uint64_t>(now_wall_ns() / 1000)),
      m_solves_(registry.counter("edgefly_mpc_solves_total", "solves", labels)),
      m_ref_rejected_(registry.counter("edgefly_mpc_reference_rejected_total", "reference messages rejected", labels)),
      m_rate_skipped_(registry.counter("edgefly_mpc_rate_skipped_total",
                                       "odometry samples not solved: due sooner than 1/rate_hz after the last solved", labels)),
      m_safe_plans_(registry.counter("edgefly_mpc_safe_plans_total", "solves that published the hover safe plan", labels)),
      m_solve_us_(registry.histogram("edgefly_mpc_solve_time_us", "solver wall time",
                                     {50, 100, 150, 200, 250, 300, 400, 500, 750, 1000, 2000, 5000, 10000}, labels)),
      m_exec_ms_(registry.histogram("edgefly_mpc_exec_ms", "odometry receive to command send (T_exec), queueing included",
                                    {0.25, 0.5, 1, 2, 3, 5, 7.5, 10, 20, 50}, labels)),
      m_delay_s_(registry.gauge("edgefly_mpc_delay_compensation_s", "delay the state was predicted ahead", labels)),
      m_feedback_(registry.counter("edgefly_mpc_relay_feedback_total",
                                   "relay status messages taken as what the vehicle flew (delay prediction)", labels)),
      m_feedback_rejected_(registry.counter("edgefly_mpc_relay_feedback_rejected_total",
                                            "relay status messages refused: unknown state or non-finite input", labels)),
      m_steps_without_feedback_(registry.counter(
          "edgefly_mpc_steps_without_feedback_total",
          "solves that had no fresh relay feedback (predicted with every plan sent; delay.feedback_max_age_s)",
          labels)) {
  for (int r = 0; r < kOdomRejectReasons; ++r)
    m_odom_rejected_[static_cast<std::size_t>(r)] =
        &registry.counter("edgefly_mpc_odom_rejected_total", "odometry rejected, by reason (the input gate's checks)",
                          with_label(labels, std::string("reason=\"") + to_string(static_cast<OdomReject>(r)) + "\""));
  // Storage sized once: the per-cycle path then never allocates.
  const auto steps = static_cast<std::size_t>(kMaxHorizonSteps);
  cmd_.plan.reserve(steps);
  cmd_msg_.plan().reserve(steps);
  cmd_.controller_id = options.controller_id;
  cmd_.edge_host_id = options.edge_host_id;
  diag_.controller_id = options.controller_id;
  status_in_.active_controller.reserve(64);  // controller ids are short: converting a status then allocates nothing
  diag_.backend = mpc.solver;
  // A preview of up to ~10 s at 100 Hz (reference.preview_s); a longer one allocates once, on arrival.
  constexpr std::size_t kPreviewSamples = 1024;
  ref_.samples.reserve(kPreviewSamples);
  ref_in_.samples.reserve(kPreviewSamples);
  work_ref_.samples.reserve(kPreviewSamples);
}

std::optional<OdomReject> MpcCycle::on_odometry(const nav_msgs::msg::Odometry& m, TimeNs receive_edge_ns) {
  last_input_mono_ns_ = now_mono_ns();
  OdometrySample s;
  const bool finite = convert::from_msg(m, s);
  const std::optional<OdomReject> why = gate_.check_odometry(finite, s, receive_edge_ns);
  if (why) {
    m_odom_rejected_[static_cast<std::size_t>(*why)]->inc();
    rejected_sample_ = s;
    rejected_receive_ns_ = receive_edge_ns;
    rejected_reason_ = *why;
    return why;
  }
  odom_ = s;
  odom_receive_ns_ = receive_edge_ns;
  odom_new_ = true;
  return std::nullopt;
}

std::string MpcCycle::describe_rejection() const {
  return gate_.describe(rejected_reason_, rejected_sample_, rejected_receive_ns_);
}

std::string MpcCycle::take_reanchor_notice() {
  if (gate_.reanchors() == reanchors_seen_) return {};
  reanchors_seen_ = gate_.reanchors();
  char text[200];
  std::snprintf(text, sizeof text,
                "odometry: the robot's stamps jumped and ran consistently for %.1f s with no sample accepted; "
                "taken up as the robot clock's new timeline (a clock step, max_odom_jump_s)",
                InputGate::kReanchorS);
  return text;
}

bool MpcCycle::convert_reference(const trajectory_msgs::msg::MultiDOFJointTrajectory& m) {
  ref_in_ok_ = convert::from_msg(m, ref_in_);
  return ref_in_ok_;
}

void MpcCycle::commit_reference(bool ok) {
  if (!ok) {
    ++ref_rejected_;
    m_ref_rejected_.inc();
    return;
  }
  std::swap(ref_, ref_in_);
  have_ref_ = true;
}

void MpcCycle::on_loop_timing(const edgefly::msg::LoopTiming& m) {
  convert::from_msg(m, timing_in_);
  if (timing_in_.controller_id != options_.controller_id) return;  // another replica's commands
  gate_.on_rtt_ms(timing_in_.rtt_ms);
}

bool MpcCycle::on_relay_status(const edgefly::msg::RelayStatus& m) {
  if (!convert::from_msg(m, status_in_)) {
    ++feedback_refused_;
    m_feedback_rejected_.inc();
    return false;
  }
  using Kind = AppliedFeedback::Kind;
  AppliedFeedback f;
  f.stamp_ns = status_in_.stamp_ns;
  f.seq = status_in_.applied_seq;
  f.input = status_in_.applied;
  if (status_in_.state == RelayState::kWait || status_in_.state == RelayState::kDisarmed)
    f.kind = Kind::kIdle;
  else if (!status_in_.applied_from_plan)
    f.kind = Kind::kRelayInput;
  else
    f.kind = status_in_.active_controller == options_.controller_id ? Kind::kOwnPlan : Kind::kOtherPlan;
  if (have_feedback_ && f.stamp_ns <= feedback_.stamp_ns) return true;  // older than the one held
  feedback_ = f;
  have_feedback_ = true;
  ++feedback_taken_;
  m_feedback_.inc();
  return true;
}

bool MpcCycle::take() {
  if (!ready()) return false;
  odom_new_ = false;
  if (!gate_.solve_due(odom_.stamp_ns)) {
    m_rate_skipped_.inc();
    return false;
  }
  work_odom_ = odom_;
  work_receive_ns_ = odom_receive_ns_;
  work_ref_ = ref_;  // copy assignment keeps work_ref_'s storage: the listener may swap ref_ during the solve
  work_delay_s_ = gate_.delay_s();  // NaN until the relay reports: the controller uses the odometry age
  work_rejected_ = gate_.rejected();
  work_ref_rejected_ = ref_rejected_;
  work_feedback_ = feedback_;
  work_have_feedback_ = have_feedback_;
  return true;
}

const SolveOutcome& MpcCycle::solve() {
  const TimeNs solve_start = now_wall_ns();
  if (work_have_feedback_) controller_.on_applied(work_feedback_);
  const std::uint64_t without = controller_.steps_without_feedback();
  const Result& r = controller_.step(work_odom_, work_ref_, solve_start, work_delay_s_, seq_ + 1);
  if (controller_.steps_without_feedback() != without) m_steps_without_feedback_.inc();
  const TimeNs solve_end = now_wall_ns();
  last_solve_mono_ns_.store(now_mono_ns());
  ++solves_;
  m_solves_.inc();
  m_solve_us_.observe(r.solve_time_us);
  m_delay_s_.set(r.delay_compensation_s);
  if (r.status == Status::kSafePlan) {
    ++safe_plans_;
    m_safe_plans_.inc();
  }
  outcome_.result = &r;
  outcome_.stamps = SolveStamps{work_odom_.stamp_ns, work_receive_ns_, solve_start, solve_end};
  fill_command(r, ++seq_, outcome_.stamps, cmd_);
  convert::to_msg(cmd_, cmd_msg_);
  // Diagnostics every K-th solve, and at once when something is wrong: a solve that is not OK, or
  // an input rejected since the last diagnostics sample (the counters are cumulative: nothing is lost).
  const bool news = r.status != Status::kOk || !same(work_rejected_, diag_rejected_) ||
                    work_ref_rejected_ != diag_ref_rejected_;
  const auto every = static_cast<std::uint64_t>(options_.diagnostics_every);
  outcome_.diagnostics = every > 0 && (news || solves() % every == 0);
  const TimeNs send = now_wall_ns();
  cmd_.send_ns = send;
  convert::set_send_stamp(send, cmd_msg_);
  outcome_.send_ns = send;
  if (outcome_.diagnostics) {
    fill_diagnostics(r, seq_, send, controller_.params().horizon_steps, solves(), safe_plans(), work_rejected_,
                     work_ref_rejected_, diag_);
    convert::to_msg(diag_, diag_msg_);
    diag_rejected_ = work_rejected_;
    diag_ref_rejected_ = work_ref_rejected_;
  }
  m_exec_ms_.observe(ns_to_s(send - work_receive_ns_) * 1e3);
  return outcome_;
}

MpcCycle::Health MpcCycle::health(TimeNs now_mono_ns, double timeout_s) const {
  const bool inputs = have_ref_ && last_input_mono_ns_ != 0 && ns_to_s(now_mono_ns - last_input_mono_ns_) < timeout_s;
  if (!inputs) return Health::kWaiting;
  return ns_to_s(now_mono_ns - last_solve_mono_ns_.load()) > timeout_s ? Health::kStuck : Health::kSolving;
}

}  // namespace edgefly::mpc
