// Controller: delay compensation, reference sampling, warm-started solve and the safe plan.
#include <edgefly/mpc/controller.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace edgefly::mpc {
namespace {

std::size_t idx(int k) { return static_cast<std::size_t>(k); }

bool finite_odometry(const OdometrySample& o) {
  return o.p_W.allFinite() && o.v_W.allFinite() && o.q_W_B.coeffs().allFinite() && o.q_W_B.norm() > 0.5;
}

/// Linear interpolation of the preview at t_ns; holds the first/last sample outside it.
/// `cursor` carries the search position between calls with increasing t_ns.
ReferenceSample sample_at(const ReferencePreview& ref, TimeNs t_ns, std::size_t* cursor, bool* past_end) {
  const auto& s = ref.samples;
  *past_end = t_ns > s.back().t_ns;
  if (t_ns <= s.front().t_ns) return s.front();
  if (t_ns >= s.back().t_ns) return s.back();
  std::size_t i = *cursor;
  if (i >= s.size() - 1 || s[i].t_ns > t_ns) i = 0;
  while (i + 1 < s.size() - 1 && s[i + 1].t_ns <= t_ns) ++i;
  *cursor = i;
  const ReferenceSample& a = s[i];
  const ReferenceSample& b = s[i + 1];
  const double span = static_cast<double>(b.t_ns - a.t_ns);
  const double w = span > 0.0 ? static_cast<double>(t_ns - a.t_ns) / span : 0.0;
  ReferenceSample r;
  r.t_ns = t_ns;
  r.p_W = a.p_W + w * (b.p_W - a.p_W);
  r.v_W = a.v_W + w * (b.v_W - a.v_W);
  r.a_W = a.a_W + w * (b.a_W - a.a_W);
  r.yaw_rad = wrap_pi(a.yaw_rad + w * wrap_pi(b.yaw_rad - a.yaw_rad));
  r.yaw_rate_rad_s = a.yaw_rate_rad_s + w * (b.yaw_rate_rad_s - a.yaw_rate_rad_s);
  return r;
}

bool finite_preview(const ReferencePreview& ref) {
  if (ref.samples.empty()) return false;
  TimeNs last = std::numeric_limits<TimeNs>::min();
  for (const auto& s : ref.samples) {
    if (!s.p_W.allFinite() || !s.v_W.allFinite() || !s.a_W.allFinite() || !std::isfinite(s.yaw_rad) ||
        !std::isfinite(s.yaw_rate_rad_s) || s.t_ns < last)
      return false;
    last = s.t_ns;
  }
  return true;
}

}  // namespace

Controller::Controller(const Params& params) : params_(params) {
  validate_or_throw(params_);
  data_ = ProblemData(params_);
  solver_ = make_solver(params_);
  result_.plan.assign(idx(params_.horizon_steps), PlanStep{});
  result_.dt_s = params_.dt_s;
  // Plans start one step apart at the odometry rate; keep enough of them to cover the largest delay.
  const int history = static_cast<int>(std::ceil(params_.max_delay_s / params_.dt_s)) + 3;
  sent_.resize(idx(history));
  for (auto& p : sent_) p.steps.assign(idx(params_.horizon_steps), PlanStep{});
}

Controller::~Controller() = default;

void Controller::reset() {
  solver_->reset();
  sent_count_ = 0;
  have_previous_ = false;
  have_feedback_ = false;
}

void Controller::seed_sent_input(const InputVec& u, TimeNs start_ns) {
  const int cap = static_cast<int>(sent_.size());
  sent_head_ = (sent_head_ + 1) % cap;
  sent_count_ = std::min(sent_count_ + 1, cap);
  SentPlan& p = sent_[idx(sent_head_)];
  p.start_ns = start_ns;
  p.seq = 0;
  p.safe = false;
  PlanStep step;
  step.thrust_mps2 = u[kThrust];
  step.roll_rad = u[kRollRef];
  step.pitch_rad = u[kPitchRef];
  step.yaw_rate_rad_s = 0.0;
  std::fill(p.steps.begin(), p.steps.end(), step);
}

void Controller::on_applied(const AppliedFeedback& feedback) {
  if (have_feedback_ && feedback.stamp_ns <= feedback_.stamp_ns) return;  // out of order: keep the newer
  feedback_ = feedback;
  have_feedback_ = true;
}

const AppliedFeedback* Controller::feedback_at(TimeNs t_ns) const {
  if (!params_.applied_feedback || !have_feedback_ || feedback_.kind == AppliedFeedback::Kind::kIdle) return nullptr;
  if (t_ns - feedback_.stamp_ns > s_to_ns(params_.feedback_max_age_s)) return nullptr;
  return &feedback_;
}

bool Controller::flown(const SentPlan& p, const AppliedFeedback* fb) const {
  if (p.safe) return false;  // the relay keeps its buffered plan (or its own hold) for a safe plan
  if (!fb) return true;
  switch (fb->kind) {
    case AppliedFeedback::Kind::kOwnPlan:
      // The plan it played, and the newer ones that had not started when it reported (they are in
      // flight); a newer one that had started and was not playing was rejected or lost.
      return p.seq == fb->seq || (p.seq > fb->seq && p.start_ns > fb->stamp_ns);
    case AppliedFeedback::Kind::kRelayInput:
      // Its own input throughout. It plays plans again only after a streak of fresh commands
      // (failsafe.recover_count), from the arrival of the one that completes it: the window of that
      // first plan, from its odometry to its start, was flown entirely on the relay's input. (Plans
      // in flight cannot be told from plans the link lost.)
      return false;
    case AppliedFeedback::Kind::kOtherPlan:  // a standby's own plans: the best guess of the active one's
    case AppliedFeedback::Kind::kIdle:
      return true;
  }
  return true;
}

const PlanStep* Controller::sent_input_at(TimeNs t_ns, TimeNs* step_end_ns, const AppliedFeedback* fb) const {
  const TimeNs dt_ns = s_to_ns(params_.dt_s);
  const int cap = static_cast<int>(sent_.size());
  TimeNs newer_start = std::numeric_limits<TimeNs>::max();
  for (int age = 0; age < sent_count_; ++age) {
    const SentPlan& p = sent_[idx((sent_head_ - age + cap) % cap)];
    if (!flown(p, fb)) continue;
    if (p.start_ns <= t_ns) {
      const int n = static_cast<int>(p.steps.size());
      const int j = std::min(static_cast<int>((t_ns - p.start_ns) / dt_ns), n - 1);
      const TimeNs end = j == n - 1 ? std::numeric_limits<TimeNs>::max() : p.start_ns + (j + 1) * dt_ns;
      *step_end_ns = std::min(end, newer_start);
      return &p.steps[idx(j)];
    }
    newer_start = std::min(newer_start, p.start_ns);
  }
  *step_end_ns = newer_start;
  return fb ? &fb->input : nullptr;  // what the relay reported flying, held
}

StateVec Controller::predict(const StateVec& x_in, double* yaw_rad, TimeNs from_ns, TimeNs to_ns) const {
  StateVec x = x_in;
  Model model = data_.model;
  const TimeNs dt_ns = s_to_ns(params_.dt_s);
  const AppliedFeedback* fb = feedback_at(from_ns);
  TimeNs t = from_ns;
  while (t < to_ns) {
    TimeNs end = 0;
    const PlanStep* step = sent_input_at(t, &end, fb);
    end = std::min({end, to_ns, t + dt_ns});
    const double h = ns_to_s(end - t);
    const InputVec u = step ? InputVec(step->thrust_mps2, step->roll_rad, step->pitch_rad) : data_.hover_input();
    model.set_yaw(*yaw_rad);
    x = model.step(x, u, h);
    if (step) *yaw_rad = wrap_pi(*yaw_rad + h * step->yaw_rate_rad_s);
    t = end;
  }
  return x;
}

void Controller::fill_references(const ReferencePreview& ref, TimeNs start_ns, double yaw_rad,
                                 double* yaw_rate_cmd) {
  const int n = params_.horizon_steps;
  const Model& m = data_.model;
  const InputVec hover = data_.hover_input();
  const double tilt = params_.max_tilt_rad;
  std::size_t cursor = 0;
  result_.reference_steps_held = 0;
  for (int k = 0; k <= n; ++k) {
    bool past_end = false;
    const ReferenceSample r = sample_at(ref, start_ns + s_to_ns(k * params_.dt_s), &cursor, &past_end);
    if (past_end) ++result_.reference_steps_held;
    if (k == 0) {
      const double cmd = params_.yaw_gain_1ps * wrap_pi(r.yaw_rad - yaw_rad) + r.yaw_rate_rad_s;
      *yaw_rate_cmd = std::clamp(cmd, -params_.max_yaw_rate_rad_s, params_.max_yaw_rate_rad_s);
    }
    StateVec& xd = data_.x_ref[idx(k)];
    xd.segment<3>(kPx) = r.p_W;
    xd.segment<3>(kVx) = r.v_W;
    xd[kRoll] = 0.0;
    xd[kPitch] = 0.0;
    InputVec ud = hover;
    if (params_.feedforward) {
      // Thrust vector that produces the reference acceleration against gravity and drag, in the yaw frame.
      const Eigen::Vector3d t_W = r.a_W + Eigen::Vector3d(m.drag[0] * r.v_W.x(), m.drag[1] * r.v_W.y(),
                                                          m.gravity_mps2 + m.drag[2] * r.v_W.z());
      const Eigen::Vector3d t_Y(m.cos_yaw * t_W.x() + m.sin_yaw * t_W.y(),
                                -m.sin_yaw * t_W.x() + m.cos_yaw * t_W.y(), t_W.z());
      const double roll = std::clamp(std::atan2(-t_Y.y(), std::hypot(t_Y.x(), t_Y.z())), -tilt, tilt);
      const double pitch = std::clamp(std::atan2(t_Y.x(), t_Y.z()), -tilt, tilt);
      xd[kRoll] = roll;
      xd[kPitch] = pitch;
      ud << t_Y.norm() / m.thrust_scale, roll / m.k_roll, pitch / m.k_pitch;
      ud = ud.cwiseMax(data_.u_min).cwiseMin(data_.u_max);
    }
    if (k < n) data_.u_ref[idx(k)] = ud;
  }
}

void Controller::safe_plan(const char* reason) {
  PlanStep hover;
  hover.thrust_mps2 = data_.hover_input()[kThrust];
  hover.roll_rad = 0.0;
  hover.pitch_rad = 0.0;
  hover.yaw_rate_rad_s = 0.0;
  std::fill(result_.plan.begin(), result_.plan.end(), hover);
  result_.status = Status::kSafePlan;
  result_.cost = std::numeric_limits<double>::quiet_NaN();
  result_.max_defect = 0.0;
  result_.safe_plan_reason = reason;
  solver_->reset();  // re-seed the warm start at hover
}

void Controller::remember_plan(std::uint64_t seq) {
  const int cap = static_cast<int>(sent_.size());
  sent_head_ = (sent_head_ + 1) % cap;
  sent_count_ = std::min(sent_count_ + 1, cap);
  SentPlan& p = sent_[idx(sent_head_)];
  p.start_ns = result_.plan_start_ns;
  p.seq = seq;
  p.safe = result_.status == Status::kSafePlan;
  std::copy(result_.plan.begin(), result_.plan.end(), p.steps.begin());
  have_previous_ = true;
  previous_start_ns_ = result_.plan_start_ns;
}

const Result& Controller::step(const OdometrySample& odom, const ReferencePreview& ref, TimeNs now_ns,
                               double delay_s, std::uint64_t plan_seq) {
  const int n = params_.horizon_steps;
  result_.iterations = 0;
  result_.solve_time_us = 0.0;
  result_.solve_stats = SolveStats{};
  result_.safe_plan_reason = "";
  result_.dt_s = params_.dt_s;

  // 1. Delay to compensate.
  double delay = std::isfinite(delay_s) ? delay_s : ns_to_s(now_ns - odom.stamp_ns);
  if (!std::isfinite(delay)) delay = 0.0;
  delay = params_.delay_compensation ? std::clamp(delay, 0.0, params_.max_delay_s) : 0.0;
  result_.delay_compensation_s = delay;
  result_.plan_start_ns = odom.stamp_ns + s_to_ns(delay);

  // 2. Validate the inputs: nothing non-finite reaches the solver or the vehicle.
  if (!finite_odometry(odom)) {
    safe_plan("non-finite odometry");
    remember_plan(plan_seq);
    return result_;
  }
  if (!finite_preview(ref)) {
    safe_plan("empty, non-finite or unordered reference preview");
    remember_plan(plan_seq);
    return result_;
  }

  // 3. Measured state (attitude relative to the yaw frame), predicted over the delay with what the
  //    vehicle flies (the relay's feedback, when fresh, says which of the sent plans that is).
  const Eigen::Vector3d rpy = euler_zyx_rad(odom.q_W_B);
  StateVec x;
  x << odom.p_W, odom.v_W, rpy[0], rpy[1];
  double yaw = rpy[2];
  const AppliedFeedback* fb = feedback_at(odom.stamp_ns);
  (fb ? steps_with_feedback_ : steps_without_feedback_).fetch_add(1, std::memory_order_relaxed);
  if (delay > 0.0) x = predict(x, &yaw, odom.stamp_ns, result_.plan_start_ns);
  data_.x0 = x;
  data_.model.set_yaw(yaw);

  // 4. Input flown just before plan[0] (u_{-1}: the rate cost weighs the step from what the vehicle
  //    flies, the relay's own input after FALLBACK included), references, warm start.
  TimeNs unused = 0;
  const PlanStep* prev = sent_input_at(result_.plan_start_ns - s_to_ns(params_.dt_s), &unused, fb);
  data_.u_prev = prev ? InputVec(prev->thrust_mps2, prev->roll_rad, prev->pitch_rad) : data_.hover_input();
  double yaw_rate_cmd = 0.0;
  fill_references(ref, result_.plan_start_ns, yaw, &yaw_rate_cmd);
  if (have_previous_) {
    const double steps = ns_to_s(result_.plan_start_ns - previous_start_ns_) / params_.dt_s;
    if (steps < -0.5 || steps > n) solver_->reset();
    else solver_->shift(static_cast<int>(std::lround(steps)));
  } else {
    solver_->reset();
  }

  // 5. Solve.
  const auto t0 = std::chrono::steady_clock::now();
  const SolveStats stats = solver_->solve(data_);
  result_.solve_time_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  result_.iterations = stats.iterations;
  result_.solve_stats = stats;

  // 6. Publish the plan, or the safe plan if anything is off.
  const auto& u = solver_->inputs();
  bool ok = stats.usable && std::isfinite(stats.cost) && std::isfinite(yaw_rate_cmd);
  for (int k = 0; k < n && ok; ++k)
    ok = u[idx(k)].allFinite() && (u[idx(k)].array() >= data_.u_min.array() - 1e-9).all() &&
         (u[idx(k)].array() <= data_.u_max.array() + 1e-9).all();
  if (!ok) {
    safe_plan("solver failed or returned a non-finite / out-of-bounds plan");
    remember_plan(plan_seq);
    return result_;
  }
  for (int k = 0; k < n; ++k) {
    PlanStep& s = result_.plan[idx(k)];
    s.thrust_mps2 = u[idx(k)][kThrust];
    s.roll_rad = u[idx(k)][kRollRef];
    s.pitch_rad = u[idx(k)][kPitchRef];
    s.yaw_rate_rad_s = yaw_rate_cmd;
  }
  result_.status = stats.converged ? Status::kOk : Status::kMaxIterations;
  result_.cost = stats.cost;
  result_.max_defect = stats.max_defect;
  remember_plan(plan_seq);
  return result_;
}

}  // namespace edgefly::mpc
