#include "kinematics/trajectory_mapping.hpp"

#include <algorithm>
#include <cmath>

#include "base/config/reader.hpp"
#include "base/trajectory_table.hpp"

namespace arkin::kinematics {

namespace {

constexpr double kDegree = 3.141592653589793 / 180.0;

std::string expand(std::string pattern, const std::string& joint, int dof) {
  for (std::size_t at = pattern.find("{joint}"); at != std::string::npos; at = pattern.find("{joint}", at)) {
    pattern.replace(at, 7, joint);
    at += joint.size();
  }
  const std::string number = std::to_string(dof);
  for (std::size_t at = pattern.find("{dof}"); at != std::string::npos; at = pattern.find("{dof}", at)) {
    pattern.replace(at, 5, number);
    at += number.size();
  }
  return pattern;
}

}  // namespace

std::string load_trajectory_mapping(const std::string& path, const RobotModel& model, TrajectoryMapping& out) {
  out = TrajectoryMapping{};
  out.file = path;
  config::Loaded loaded = config::load_file(path);
  if (!loaded.reader) return loaded.error;
  const config::Reader& root = *loaded.reader;
  root.reject_unknown_keys(
      {"time", "time_unit", "angle_unit", "length_unit", "torque_unit", "position", "velocity", "torque", "joints"});
  out.time = root.string_or("time", "t");
  out.time_scale = root.one_of_or("time_unit", {"s", "ms"}, "s") == "ms" ? 1e-3 : 1.0;
  const double angle = root.one_of_or("angle_unit", {"rad", "deg"}, "rad") == "deg" ? kDegree : 1.0;
  const double length = root.one_of_or("length_unit", {"m", "mm"}, "m") == "mm" ? 1e-3 : 1.0;
  const double torque = root.one_of_or("torque_unit", {"N m", "N mm"}, "N m") == "N mm" ? 1e-3 : 1.0;
  const std::string position = root.string("position");
  const std::string velocity = root.string_or("velocity", "");
  const std::string torque_pattern = root.string_or("torque", "");
  std::optional<config::Reader> joints = root.optional_table("joints");
  if (joints) {
    for (const std::string& name : joints->keys()) {
      const bool known = std::any_of(model.joints.begin(), model.joints.end(),
                                     [&](const Joint& j) { return j.name == name && j.dof_count > 0; });
      if (!known) joints->error(name, "the model has no moving joint named \"" + name + "\"");
    }
  }
  out.dofs.resize(static_cast<std::size_t>(model.dof));
  for (const Joint& joint : model.joints) {
    std::optional<config::Reader> own = joints ? joints->optional_table(joint.name) : std::nullopt;
    if (own) own->reject_unknown_keys({"position", "velocity", "torque", "sign", "offset"});
    for (int k = 0; k < joint.dof_count; ++k) {
      DofColumns& d = out.dofs[static_cast<std::size_t>(joint.first_dof + k)];
      const bool prismatic = joint.type == JointType::kPrismatic;
      d.position_scale = prismatic ? length : angle;
      d.torque_scale = prismatic ? 1.0 : torque;  // a prismatic joint's force is in N
      d.position = expand(own ? own->string_or("position", position) : position, joint.name, k + 1);
      d.velocity = expand(own ? own->string_or("velocity", velocity) : velocity, joint.name, k + 1);
      d.torque = expand(own ? own->string_or("torque", torque_pattern) : torque_pattern, joint.name, k + 1);
      if (own) {
        const std::int64_t sign = own->integer_in_or("sign", -1, 1, 1);
        if (sign == 0) own->error("sign", "expected 1 or -1, got 0");
        d.sign = sign < 0 ? -1.0 : 1.0;
        d.offset = own->number_or("offset", 0.0);
      }
    }
  }
  return root.ok() ? std::string() : root.errors().text();
}

Trajectory load_mapped_trajectory(const std::string& csv, const TrajectoryMapping& mapping, const RobotModel& model,
                                  bool clamp) {
  Trajectory out;
  TrajectoryTable table;
  if (std::string e = load_trajectory_table(csv, table, mapping.time); !e.empty()) {
    out.errors.push_back(e);
    return out;
  }
  const std::size_t n = mapping.dofs.size();
  std::vector<int> position(n, -1), velocity(n, -1), torque(n, -1);
  bool has_qd = true, has_tau = true;
  for (std::size_t i = 0; i < n; ++i) {
    const DofColumns& d = mapping.dofs[i];
    auto column = [&](const std::string& name, const char* what) {
      const int c = table.find(name);
      if (c < 0) {
        out.errors.push_back(csv + ": no column \"" + name + "\" (" + what + " of q" + std::to_string(i + 1) + " in " +
                             mapping.file + ")");
      }
      return c;
    };
    position[i] = column(d.position, "the position");
    if (d.velocity.empty())
      has_qd = false;
    else
      velocity[i] = column(d.velocity, "the velocity");
    if (d.torque.empty())
      has_tau = false;
    else
      torque[i] = column(d.torque, "the torque");
  }
  if (!out.errors.empty()) return out;
  // Limits in the log's own units, so that a message quotes numbers as the file has them.
  for (std::size_t i = 0; i < n; ++i) {
    const DofColumns& d = mapping.dofs[i];
    const DofLimits& l = model.dof_limits[i];
    const double a = (l.lower - d.offset) / (d.sign * d.position_scale);
    const double b = (l.upper - d.offset) / (d.sign * d.position_scale);
    if (std::string e = check_positions(table, static_cast<std::size_t>(position[i]), std::min(a, b), std::max(a, b),
                                        clamp, out.clamped);
        !e.empty()) {
      out.errors.push_back(e);
      return out;
    }
  }
  const int dof = model.dof;
  for (std::size_t r = 0; r < table.rows(); ++r) {
    out.t.push_back(table.at(r, table.time_column) * mapping.time_scale);
    JointVector q(dof), qd(dof), tau(dof);
    for (std::size_t i = 0; i < n; ++i) {
      const DofColumns& d = mapping.dofs[i];
      const auto k = static_cast<int>(i);
      // Clamped positions may sit a rounding error outside after the unit change: keep them inside.
      q[k] = std::clamp(d.sign * d.position_scale * table.at(r, static_cast<std::size_t>(position[i])) + d.offset,
                        model.dof_limits[i].lower, model.dof_limits[i].upper);
      if (has_qd) {
        qd[k] = d.sign * d.position_scale / mapping.time_scale * table.at(r, static_cast<std::size_t>(velocity[i]));
      }
      if (has_tau) tau[k] = d.sign * d.torque_scale * table.at(r, static_cast<std::size_t>(torque[i]));
    }
    out.q.push_back(q);
    if (has_qd) out.qd.push_back(qd);
    if (has_tau) out.tau.push_back(tau);
  }
  return out;
}

}  // namespace arkin::kinematics
