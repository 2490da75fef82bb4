#include "kinematics/jacobian.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace arkin::kinematics {

void tool_jacobian(const RobotModel& model, KinData& data) noexcept {
  data.J.setZero(6, model.dof);
  const Eigen::Vector3d& p_tool = data.T_world_tool.t;
  for (int k = 0; k < model.dof; ++k) {
    if (!model.dof_moves_tool[static_cast<std::size_t>(k)]) continue;
    const auto s = static_cast<std::size_t>(model.dof_segment[static_cast<std::size_t>(k)]);
    const Pose3& T = data.T_world_joint[s];
    const Eigen::Vector3d z = T.R * model.segments[s].axis;
    if (model.segments[s].motion == SegmentMotion::kRevolute) {
      data.J.col(k).head<3>() = z.cross(p_tool - T.t);
      data.J.col(k).tail<3>() = z;
    } else {
      data.J.col(k).head<3>() = z;
      data.J.col(k).tail<3>().setZero();
    }
  }
}

double manipulability(const RobotModel& model, const KinData& data) noexcept {
  double det = 0.0;
  if (model.dof >= 6) {
    const Eigen::Matrix<double, 6, 6> JJt = data.J * data.J.transpose();
    det = JJt.determinant();
  } else {
    const JointMatrix JtJ = data.J.transpose() * data.J;
    det = JtJ.determinant();
  }
  return det > 0.0 ? std::sqrt(det) : 0.0;
}

}  // namespace arkin::kinematics
