// --solve-once: JSON in, one Controller step, JSON out.
#include <edgefly/mpc/controller.hpp>
#include <edgefly/mpc/solve_once.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <stdexcept>

namespace edgefly::mpc {
namespace {

using nlohmann::json;

Eigen::Vector3d vec3(const json& j, const char* key, const Eigen::Vector3d& fallback) {
  if (!j.contains(key)) return fallback;
  const json& v = j.at(key);
  if (!v.is_array() || v.size() != 3) throw std::invalid_argument(std::string(key) + ": needs 3 numbers");
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

}  // namespace

std::string solve_once_json(const std::string& text) {
  json in;
  try {
    in = json::parse(text);
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("solve-once input: not valid JSON (") + e.what() + ")");
  }
  try {
    Params params;
    params::Table table;
    bind(table, params);
    std::vector<std::string> errors;
    if (in.contains("params")) {
      const json& p = in.at("params");
      if (p.is_object()) {
        for (const auto& [key, value] : p.items()) {
          auto e = table.set(key + "=" + value.dump());
          errors.insert(errors.end(), e.begin(), e.end());
        }
      } else if (p.is_array()) {
        for (const auto& kv : p) {
          auto e = table.set(kv.get<std::string>());
          errors.insert(errors.end(), e.begin(), e.end());
        }
      } else {
        throw std::invalid_argument("params: must be an object or a list of \"key=value\"");
      }
    }
    if (errors.empty()) errors = table.validate();
    if (!errors.empty()) throw params::ConfigError(params::join(errors));
    params.delay_compensation = false;  // one solve: there are no plans sent before it

    const json& st = in.at("state");
    OdometrySample odom;
    odom.stamp_ns = 0;
    odom.p_W = vec3(st, "p_W", Eigen::Vector3d::Zero());
    odom.v_W = vec3(st, "v_W", Eigen::Vector3d::Zero());
    if (st.contains("q_W_B")) {
      const json& q = st.at("q_W_B");
      if (!q.is_array() || q.size() != 4) throw std::invalid_argument("state.q_W_B: needs [w, x, y, z]");
      odom.q_W_B = Eigen::Quaterniond(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>());
    } else {
      const double roll = st.value("roll_rad", 0.0), pitch = st.value("pitch_rad", 0.0), yaw = st.value("yaw_rad", 0.0);
      odom.q_W_B = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
    }

    ReferencePreview ref;
    ref.dt_s = params.dt_s;
    const json& rs = in.at("reference");
    if (!rs.is_array() || rs.empty()) throw std::invalid_argument("reference: needs a non-empty list of samples");
    for (const auto& r : rs) {
      ReferenceSample s;
      s.t_ns = s_to_ns(r.value("t_s", 0.0));
      s.p_W = vec3(r, "p_W", Eigen::Vector3d::Zero());
      s.v_W = vec3(r, "v_W", Eigen::Vector3d::Zero());
      s.a_W = vec3(r, "a_W", Eigen::Vector3d::Zero());
      s.yaw_rad = r.value("yaw_rad", 0.0);
      s.yaw_rate_rad_s = r.value("yaw_rate_rad_s", 0.0);
      ref.samples.push_back(s);
    }
    ref.stamp_ns = ref.samples.front().t_ns;

    Controller controller(params);
    if (in.contains("u_prev")) {
      // u_{-1} of the rate cost: the input that was flying during the step before this plan.
      const Eigen::Vector3d u = vec3(in, "u_prev", Eigen::Vector3d::Zero());
      controller.seed_sent_input(InputVec(u.x(), u.y(), u.z()), odom.stamp_ns - s_to_ns(params.dt_s));
    }
    const Result& r = controller.step(odom, ref, odom.stamp_ns, 0.0);
    json out;
    out["status"] = static_cast<int>(r.status);
    out["status_name"] = to_string(r.status);
    out["iterations"] = r.iterations;
    out["cost"] = std::isfinite(r.cost) ? json(r.cost) : json(nullptr);
    out["max_defect"] = r.max_defect;
    out["solve_time_us"] = r.solve_time_us;
    out["backend"] = params.solver;
    out["reference_steps_held"] = r.reference_steps_held;
    if (r.status == Status::kSafePlan) out["safe_plan_reason"] = r.safe_plan_reason;
    const PlanStep& u0 = r.plan.front();
    out["first_input"] = {{"thrust_mps2", u0.thrust_mps2},
                          {"roll_rad", u0.roll_rad},
                          {"pitch_rad", u0.pitch_rad},
                          {"yaw_rate_rad_s", u0.yaw_rate_rad_s}};
    return out.dump(2);
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("solve-once input: ") + e.what());
  }
}

}  // namespace edgefly::mpc
