#include "kinematics/trajectory_csv.hpp"

#include <charconv>
#include <fstream>
#include <sstream>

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

Trajectory load_trajectory_csv(const std::string& path, int dof) {
  Trajectory out;
  std::ifstream in(path);
  if (!in) {
    out.errors.push_back(path + ": cannot open file");
    return out;
  }
  std::string line;
  std::getline(in, line);
  std::vector<std::string> columns;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) columns.push_back(c);
  }
  auto expect = [&](std::size_t index, const std::string& name) {
    return index < columns.size() && columns[index] == name;
  };
  bool ok = expect(0, "t");
  for (int i = 1; i <= dof; ++i) ok = ok && expect(static_cast<std::size_t>(i), "q" + std::to_string(i));
  if (!ok) {
    out.errors.push_back(path + ":1: expected the header to start with t,q1..q" + std::to_string(dof));
    return out;
  }
  const auto n = static_cast<std::size_t>(dof);  // column indices are size_t: one conversion here
  bool has_qd = true;
  for (std::size_t i = 1; i <= n; ++i) has_qd = has_qd && expect(n + i, "qd" + std::to_string(i));
  bool has_tau = has_qd;
  for (std::size_t i = 1; i <= n; ++i) {
    has_tau = has_tau && expect(2 * n + i, "qdd" + std::to_string(i)) && expect(3 * n + i, "tau" + std::to_string(i));
  }
  const std::size_t needed = (has_tau ? 4 : has_qd ? 2 : 1) * n + 1;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    std::vector<double> values;
    const char* p = line.data();
    const char* end = line.data() + line.size();
    while (p < end && values.size() < needed) {
      double v = 0.0;
      const auto r = std::from_chars(p, end, v);
      if (r.ec != std::errc()) break;
      values.push_back(v);
      p = r.ptr;
      if (p < end && *p == ',') ++p;
    }
    if (values.size() < needed) {
      out.errors.push_back(path + ":" + std::to_string(line_number) + ": expected " + std::to_string(needed) +
                           " numbers");
      return out;
    }
    if (!out.t.empty() && !(values[0] > out.t.back())) {
      out.errors.push_back(path + ":" + std::to_string(line_number) + ": expected strictly increasing t");
      return out;
    }
    out.t.push_back(values[0]);
    JointVector q(dof), qd(dof);
    for (int i = 0; i < dof; ++i) q[i] = values[1 + static_cast<std::size_t>(i)];
    out.q.push_back(q);
    if (has_qd) {
      for (int i = 0; i < dof; ++i) qd[i] = values[1 + n + static_cast<std::size_t>(i)];
      out.qd.push_back(qd);
    }
    if (has_tau) {
      JointVector tau(dof);
      for (int i = 0; i < dof; ++i) tau[i] = values[1 + 3 * n + static_cast<std::size_t>(i)];
      out.tau.push_back(tau);
    }
  }
  if (out.t.empty()) out.errors.push_back(path + ": no samples");
  return out;
}

}  // namespace arkin::kinematics
