// Rigid-body multirotor physics and its RK4 integrator; see multirotor_dynamics.hpp and the model
// equations in docs/vehicle.md.
#include "edgefly/state_publisher/multirotor_dynamics.hpp"

#include <algorithm>
#include <cmath>

namespace edgefly::vehicle {

bool State::all_finite() const {
  return p_W.allFinite() && v_W.allFinite() && q_W_B.coeffs().allFinite() && w_B.allFinite() &&
         rotor_speed_rad_s.allFinite();
}

MultirotorDynamics::MultirotorDynamics(const VehicleParams& vehicle, const DynamicsOptions& options)
    : vehicle_(vehicle), options_(options), inertia_inv_B_(vehicle.inertia_B_kgm2.inverse()) {}

Wrench MultirotorDynamics::wrench(const RotorVector& w_rotor, const Eigen::Vector3d& v_air_B,
                                  const Eigen::Vector3d& w_B) const {
  Wrench out;
  const Eigen::Vector3d e_z = Eigen::Vector3d::UnitZ();
  for (int i = 0; i < vehicle_.rotor_count(); ++i) {
    const RotorParams& r = vehicle_.rotors[static_cast<std::size_t>(i)];
    const double w = std::max(0.0, w_rotor(i));
    const double f = vehicle_.motor_constant_n_s2 * w * w;
    out.force_B.z() += f;
    out.torque_B += r.p_B.cross(f * e_z);
    // A rotor spinning ccw (+z) drags the body cw: reaction moment -spin * k_m * f about z.
    out.torque_B.z() -= static_cast<double>(r.spin) * vehicle_.moment_constant_m * f;
    if (options_.rotor_drag && vehicle_.rotor_drag_coefficient > 0.0) {
      // RotorS: the blades' in-plane drag grows with rotor speed and the hub's in-plane airspeed.
      Eigen::Vector3d v_hub_B = v_air_B + w_B.cross(r.p_B);
      v_hub_B.z() = 0.0;
      const Eigen::Vector3d f_drag_B = -w * vehicle_.rotor_drag_coefficient * v_hub_B;
      out.force_B += f_drag_B;
      out.torque_B += r.p_B.cross(f_drag_B);
    }
  }
  if (options_.body_drag) {
    out.force_B -= vehicle_.body_drag_n_s_m.cwiseProduct(v_air_B);
  }
  return out;
}

RotorVector MultirotorDynamics::rotor_rate(const RotorVector& w, const RotorVector& w_cmd) const {
  RotorVector dw(w.size());
  for (int i = 0; i < w.size(); ++i) {
    const double cmd = std::clamp(w_cmd(i), 0.0, vehicle_.max_rot_velocity_rad_s);
    // Motors spin up faster than they spin down (drag only brakes them): separate time constants.
    const double tau = cmd > w(i) ? vehicle_.time_constant_up_s : vehicle_.time_constant_down_s;
    dw(i) = (cmd - w(i)) / tau;
  }
  return dw;
}

StateDot MultirotorDynamics::derivative(const State& x, const RotorVector& w_cmd, const Eigen::Vector3d& wind_W) const {
  StateDot d;
  const Eigen::Quaterniond q = x.q_W_B.normalized();
  const Eigen::Matrix3d R_W_B = q.toRotationMatrix();
  const Eigen::Vector3d v_air_B = R_W_B.transpose() * (x.v_W - wind_W);
  const Wrench f = wrench(x.rotor_speed_rad_s, v_air_B, x.w_B);

  d.p_dot_W = x.v_W;
  d.v_dot_W = R_W_B * f.force_B / vehicle_.mass_kg - options_.gravity_mps2 * Eigen::Vector3d::UnitZ();
  const Eigen::Quaterniond w_quat(0.0, x.w_B.x(), x.w_B.y(), x.w_B.z());
  d.q_dot = 0.5 * (x.q_W_B * w_quat).coeffs();
  const Eigen::Vector3d Iw = vehicle_.inertia_B_kgm2 * x.w_B;
  d.w_dot_B = inertia_inv_B_ * (f.torque_B - x.w_B.cross(Iw));
  d.rotor_dot = rotor_rate(x.rotor_speed_rad_s, w_cmd);
  return d;
}

namespace {

State add_scaled(const State& x, const StateDot& d, double h) {
  State y = x;
  y.p_W += h * d.p_dot_W;
  y.v_W += h * d.v_dot_W;
  y.q_W_B.coeffs() += h * d.q_dot;
  y.w_B += h * d.w_dot_B;
  y.rotor_speed_rad_s += h * d.rotor_dot;
  return y;
}

}  // namespace

void MultirotorDynamics::step(State& x, const RotorVector& w_cmd, const Eigen::Vector3d& wind_W, double dt_s) const {
  const double h = dt_s;
  if (x.landed && options_.ground_contact) {
    // On the ground only the motors move; the body is held until thrust lifts it (below).
    const RotorVector w0 = x.rotor_speed_rad_s;
    const RotorVector k1 = rotor_rate(w0, w_cmd);
    const RotorVector k2 = rotor_rate(w0 + 0.5 * h * k1, w_cmd);
    const RotorVector k3 = rotor_rate(w0 + 0.5 * h * k2, w_cmd);
    const RotorVector k4 = rotor_rate(w0 + h * k3, w_cmd);
    x.rotor_speed_rad_s = w0 + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  } else {
    const StateDot k1 = derivative(x, w_cmd, wind_W);
    const StateDot k2 = derivative(add_scaled(x, k1, 0.5 * h), w_cmd, wind_W);
    const StateDot k3 = derivative(add_scaled(x, k2, 0.5 * h), w_cmd, wind_W);
    const StateDot k4 = derivative(add_scaled(x, k3, h), w_cmd, wind_W);
    x.p_W += (h / 6.0) * (k1.p_dot_W + 2.0 * k2.p_dot_W + 2.0 * k3.p_dot_W + k4.p_dot_W);
    x.v_W += (h / 6.0) * (k1.v_dot_W + 2.0 * k2.v_dot_W + 2.0 * k3.v_dot_W + k4.v_dot_W);
    x.q_W_B.coeffs() += (h / 6.0) * (k1.q_dot + 2.0 * k2.q_dot + 2.0 * k3.q_dot + k4.q_dot);
    x.q_W_B.normalize();
    x.w_B += (h / 6.0) * (k1.w_dot_B + 2.0 * k2.w_dot_B + 2.0 * k3.w_dot_B + k4.w_dot_B);
    x.rotor_speed_rad_s += (h / 6.0) * (k1.rotor_dot + 2.0 * k2.rotor_dot + 2.0 * k3.rotor_dot + k4.rotor_dot);
  }
  x.rotor_speed_rad_s = x.rotor_speed_rad_s.cwiseMax(0.0).cwiseMin(vehicle_.max_rot_velocity_rad_s);
  if (options_.ground_contact) ground_contact(x, wind_W);
}

void MultirotorDynamics::ground_contact(State& x, const Eigen::Vector3d& wind_W) const {
  const double weight_n = vehicle_.mass_kg * options_.gravity_mps2;
  const Eigen::Matrix3d R_W_B = x.q_W_B.toRotationMatrix();
  const Wrench f = wrench(x.rotor_speed_rad_s, R_W_B.transpose() * (x.v_W - wind_W), x.w_B);
  const double lift_n = (R_W_B * f.force_B).z();
  if (x.landed) {
    if (lift_n > weight_n) x.landed = false;  // takes off; the next step integrates the body again
    return;
  }
  if (x.p_W.z() >= 0.0) return;
  x.p_W.z() = 0.0;
  if (lift_n > weight_n) {
    x.v_W.z() = std::max(0.0, x.v_W.z());  // grazing the ground while climbing away
    return;
  }
  // Touchdown: the landing gear takes the load. The ground is modelled as sticky and level: the
  // vehicle stops and sits upright, keeping its heading (no tipping over, no sliding).
  x.landed = true;
  x.v_W.setZero();
  x.w_B.setZero();
  const double yaw = euler_zyx_rad(x.q_W_B).z();
  x.q_W_B = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

}  // namespace edgefly::vehicle
