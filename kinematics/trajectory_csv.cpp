#include "kinematics/trajectory_csv.hpp"

#include <charconv>

#include "base/trajectory_table.hpp"

namespace arkin::kinematics {

std::string trajectory_header(const RobotModel& model) {
  std::string h = "t";
  const char* groups[4] = {"q", "qd", "qdd", "tau"};
  for (const char* g : groups) {
    for (int i = 1; i <= model.dof; ++i) h += "," + std::string(g) + std::to_string(i);
  }
  const char* parts[6] = {"fx", "fy", "fz", "tx", "ty", "tz"};
  for (const Joint& j : model.joints) {
    for (const char* p : parts) h += "," + j.name + "_" + p;
  }
  h += ",kinetic_j,potential_j\n";
  return h;
}

namespace {
void append_number(std::string& out, double x) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, x, std::chars_format::general, 17);
  out.push_back(',');
  out.append(buffer, r.ptr);
}
}  // namespace

void append_trajectory_row(const RobotModel& model, const TrajectorySample& s, std::string& out) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, s.t, std::chars_format::general, 17);
  out.append(buffer, r.ptr);
  for (const JointVector* v : {&s.q, &s.qd, &s.qdd, &s.tau}) {
    for (int i = 0; i < model.dof; ++i) append_number(out, (*v)[i]);
  }
  for (std::size_t j = 0; j < model.joints.size(); ++j) {
    for (int k = 0; k < 3; ++k) append_number(out, s.reactions[j].force[k]);
    for (int k = 0; k < 3; ++k) append_number(out, s.reactions[j].torque[k]);
  }
  append_number(out, s.energy.kinetic);
  append_number(out, s.energy.potential);
  out.push_back('\n');
}

Trajectory load_trajectory_csv(const std::string& path, const RobotModel& model, bool clamp) {
  Trajectory out;
  TrajectoryTable table;
  if (std::string e = load_trajectory_table(path, table); !e.empty()) {
    out.errors.push_back(e);
    return out;
  }
  const int dof = model.dof;
  const auto n = static_cast<std::size_t>(dof);
  auto expect = [&](std::size_t index, const std::string& name) {
    return index < table.columns.size() && table.columns[index] == name;
  };
  bool ok = true;
  for (std::size_t i = 1; i <= n; ++i) ok = ok && expect(i, "q" + std::to_string(i));
  if (!ok) {
    out.errors.push_back(path + ": expected the header to start with t,q1..q" + std::to_string(dof));
    return out;
  }
  bool has_qd = true;
  for (std::size_t i = 1; i <= n; ++i) has_qd = has_qd && expect(n + i, "qd" + std::to_string(i));
  bool has_tau = has_qd;
  for (std::size_t i = 1; i <= n; ++i) {
    has_tau = has_tau && expect(2 * n + i, "qdd" + std::to_string(i)) && expect(3 * n + i, "tau" + std::to_string(i));
  }
  // Joint positions inside the model's limits (a full-turn joint's file values are wrapped into them first).
  for (std::size_t i = 0; i < n; ++i) {
    const DofLimits& l = model.dof_limits[i];
    if (std::string e = check_positions(table, 1 + i, l.lower, l.upper, clamp, out.clamped); !e.empty()) {
      out.errors.push_back(e);
      return out;
    }
  }
  for (std::size_t r = 0; r < table.rows(); ++r) {
    out.t.push_back(table.at(r, 0));
    JointVector q(dof), qd(dof), tau(dof);
    for (std::size_t i = 0; i < n; ++i) q[static_cast<int>(i)] = table.at(r, 1 + i);
    out.q.push_back(q);
    if (has_qd) {
      for (std::size_t i = 0; i < n; ++i) qd[static_cast<int>(i)] = table.at(r, 1 + n + i);
      out.qd.push_back(qd);
    }
    if (has_tau) {
      for (std::size_t i = 0; i < n; ++i) tau[static_cast<int>(i)] = table.at(r, 1 + 3 * n + i);
      out.tau.push_back(tau);
    }
  }
  return out;
}

}  // namespace arkin::kinematics
