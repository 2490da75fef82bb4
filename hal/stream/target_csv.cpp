#include "hal/stream/target_csv.hpp"

namespace arkin::hal {

std::string parse_target_csv(std::string_view text, const std::string& name, std::size_t joints,
                             TargetTrajectory& out) {
  out = TargetTrajectory{};
  out.joints = joints;
  if (joints == 0 || joints > limits::kMaxNodes) {
    return name + ": joints must be 1.." + std::to_string(limits::kMaxNodes);
  }
  TrajectoryTable table;
  if (std::string e = parse_trajectory_table(text, name, table); !e.empty()) return e;
  return from_table(table, joints, out);
}

std::string from_table(const TrajectoryTable& table, std::size_t joints, TargetTrajectory& out) {
  out = TargetTrajectory{};
  out.joints = joints;
  for (std::size_t j = 0; j < joints; ++j) {
    const std::string want = "q" + std::to_string(j + 1);
    if (table.columns.size() <= j + 1 || table.columns[j + 1] != want) {
      return table.name + ":" + std::to_string(table.lines.empty() ? 1 : table.lines.front() - 1) +
             ": expected column " + std::to_string(j + 2) + " to be " + want + " (header t,q1..q" +
             std::to_string(joints) + ")";
    }
  }
  for (std::size_t r = 0; r < table.rows(); ++r) {
    out.t_s.push_back(table.at(r, 0));
    JointArray q{};
    for (std::size_t j = 0; j < joints; ++j) q[j] = table.at(r, j + 1);
    out.q.push_back(q);
  }
  return {};
}

std::string load_target_csv(const std::string& path, std::size_t joints, TargetTrajectory& out) {
  TrajectoryTable table;
  if (std::string e = load_trajectory_table(path, table); !e.empty()) return e;
  return from_table(table, joints, out);
}

void sample_trajectory(const TargetTrajectory& tr, TrajectoryCursor& cursor, double t_s, JointArray& out) noexcept {
  const std::size_t n = tr.t_s.size();
  if (n == 0) return;
  if (cursor.row >= n || tr.t_s[cursor.row] > t_s) cursor.row = 0;
  while (cursor.row + 1 < n && tr.t_s[cursor.row + 1] <= t_s) ++cursor.row;
  const std::size_t i = cursor.row;
  if (i + 1 >= n || t_s <= tr.t_s[0]) {
    const std::size_t k = t_s <= tr.t_s[0] ? 0 : n - 1;
    for (std::size_t j = 0; j < tr.joints; ++j) out[j] = tr.q[k][j];
    return;
  }
  const double w = (t_s - tr.t_s[i]) / (tr.t_s[i + 1] - tr.t_s[i]);
  for (std::size_t j = 0; j < tr.joints; ++j) out[j] = tr.q[i][j] + w * (tr.q[i + 1][j] - tr.q[i][j]);
}

}  // namespace arkin::hal
