#include "kinematics/simulation.hpp"

#include <cmath>

#include "base/config/reader.hpp"

namespace arkin::kinematics {

const char* to_string(Integrator integrator) noexcept {
  return integrator == Integrator::kRk4 ? "rk4" : "semi_implicit_euler";
}

namespace {

// Piecewise-linear value at t (held before the first and after the last key); slope into `rate`.
void interpolate(const std::vector<TimedJointValues>& keys, double t, JointVector& value, JointVector* rate) noexcept {
  if (rate != nullptr) rate->setZero();
  if (t <= keys.front().t) {
    value = keys.front().values;
    return;
  }
  if (t >= keys.back().t) {
    value = keys.back().values;
    return;
  }
  std::size_t i = 1;
  while (keys[i].t < t) ++i;  // bounded by keys.size(): t < keys.back().t
  const TimedJointValues& a = keys[i - 1];
  const TimedJointValues& b = keys[i];
  const double span = b.t - a.t;
  const double s = span > 0.0 ? (t - a.t) / span : 1.0;
  value = a.values + s * (b.values - a.values);
  if (rate != nullptr && span > 0.0) *rate = (b.values - a.values) / span;
}

JointVector vector_of(const std::vector<double>& v) {
  JointVector out(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) out[static_cast<Eigen::Index>(i)] = v[i];
  return out;
}

LoadedScript read_script(const config::Reader& r, const RobotModel& model) {
  LoadedScript out;
  SimulationScript s;
  const auto n = static_cast<std::size_t>(model.dof);
  r.reject_unknown_keys({"integrator", "q0", "qd0", "saturate", "pd", "setpoint", "torque"});
  s.integrator = r.one_of_or("integrator", {"rk4", "semi_implicit_euler"}, "rk4") == "rk4"
                     ? Integrator::kRk4
                     : Integrator::kSemiImplicitEuler;
  s.q0 = r.has("q0") ? vector_of(r.numbers("q0", n)) : model.zero();
  s.qd0 = r.has("qd0") ? vector_of(r.numbers("qd0", n)) : model.zero();
  s.saturate = r.boolean_or("saturate", true);
  s.kp = model.zero();
  s.kd = model.zero();
  if (auto pd = r.optional_table("pd")) {
    pd->reject_unknown_keys({"kp", "kd"});
    s.kp = vector_of(pd->numbers("kp", n));
    s.kd = vector_of(pd->numbers("kd", n));
  }
  auto read_keys = [&](const char* table, const char* key, std::vector<TimedJointValues>& keys) {
    double last_t = -INFINITY;
    for (const config::Reader& k : r.tables(table)) {
      k.reject_unknown_keys({"t", key});
      TimedJointValues v;
      v.t = k.non_negative_number("t");
      v.values = vector_of(k.numbers(key, n));
      if (v.t < last_t) k.error("t", "expected keys in increasing time");
      last_t = v.t;
      keys.push_back(v);
    }
  };
  read_keys("setpoint", "q", s.setpoints);
  read_keys("torque", "tau", s.torques);
  const bool has_pd = s.kp.size() == model.dof && (s.kp.array() != 0.0 || s.kd.array() != 0.0).any();
  if (has_pd && s.setpoints.empty()) r.error("setpoint", "PD gains need at least one [[setpoint]]");
  if (!r.ok()) {
    out.errors = r.errors().messages();
    return out;
  }
  for (int i = 0; i < model.dof; ++i) {
    const DofLimits& l = model.dof_limits[static_cast<std::size_t>(i)];
    if (s.q0[i] < l.lower || s.q0[i] > l.upper) {
      out.errors.push_back(r.location_of("q0") + ": q0: " + model.dof_name(i) + " = " + std::to_string(s.q0[i]) +
                           " is outside its limits");
    }
  }
  if (out.errors.empty()) out.script = std::move(s);
  return out;
}

}  // namespace

LoadedScript load_simulation_script(const std::string& path, const RobotModel& model) {
  config::Loaded loaded = config::load_file(path);
  if (!loaded.reader) return {std::nullopt, {loaded.error}};
  return read_script(*loaded.reader, model);
}

LoadedScript load_simulation_script_string(const std::string& text, const std::string& display_name,
                                           const RobotModel& model) {
  config::Loaded loaded = config::load_string(text, display_name);
  if (!loaded.reader) return {std::nullopt, {loaded.error}};
  return read_script(*loaded.reader, model);
}

void motor_torque(const RobotModel& model, const SimulationScript& script, double t, const JointVector& q,
                  const JointVector& qd, JointVector& tau) noexcept {
  tau.setZero(model.dof);
  if (!script.torques.empty()) interpolate(script.torques, t, tau, nullptr);
  if (!script.setpoints.empty()) {
    JointVector q_ref(model.dof), qd_ref(model.dof);
    interpolate(script.setpoints, t, q_ref, &qd_ref);
    tau += script.kp.cwiseProduct(q_ref - q) + script.kd.cwiseProduct(qd_ref - qd);
  }
  if (script.saturate) {
    for (int i = 0; i < model.dof; ++i) {
      const double e = model.dof_limits[static_cast<std::size_t>(i)].effort;
      tau[i] = tau[i] > e ? e : (tau[i] < -e ? -e : tau[i]);
    }
  }
}

Status simulate(const RobotModel& model, KinData& data, const SimulationScript& script, double duration, double dt,
                const std::function<bool(const TrajectorySample&)>& on_sample,
                const std::function<void(double)>& on_progress) {
  if (!(dt > 0.0) || !(duration >= 0.0) || !std::isfinite(duration)) {
    return {StatusCode::kInvalidArgument, "simulate: expected dt > 0 and a finite duration >= 0"};
  }
  const auto steps = static_cast<long long>(std::llround(duration / dt));
  JointVector q = script.q0, qd = script.qd0, qdd(model.dof);
  auto torque = [&](double t, const JointVector& qi, const JointVector& vi, JointVector& tau) {
    motor_torque(model, script, t, qi, vi, tau);
  };
  TrajectorySample sample;
  long long last_percent = -1;
  for (long long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    sample.t = t;
    sample.q = q;
    sample.qd = qd;
    motor_torque(model, script, t, q, qd, sample.tau);
    if (Status st = forward_dynamics(model, data, q, qd, sample.tau); !st) return st;
    sample.qdd = data.qdd;
    if (Status st = rnea(model, data, q, qd, sample.qdd); !st) return st;
    for (std::size_t j = 0; j < model.joints.size(); ++j)
      sample.reactions[j] = joint_reaction(model, data, static_cast<int>(j));
    sample.energy = energy(model, data, q, qd);
    if (!on_sample(sample)) return Status::ok();
    if (on_progress && steps > 0) {
      const long long percent = k * 100 / steps;
      if (percent != last_percent) {
        last_percent = percent;
        on_progress(static_cast<double>(k) / static_cast<double>(steps));
      }
    }
    if (k == steps) break;
    if (Status st = integrate_step(script.integrator, model, data, t, dt, q, qd, torque, qdd); !st) return st;
    if (!q.allFinite() || !qd.allFinite()) return {StatusCode::kInvalidArgument, "simulate: the state diverged"};
  }
  return Status::ok();
}

}  // namespace arkin::kinematics
