// `arkin fk --model M q1 ... qn`: the tool pose (world frame) for joint values; --links adds every body.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/model_option.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/jacobian.hpp"

namespace arkin_fk_command {  // named: `arkin` is a unity build (CMakeLists.txt)

struct Options {
  arkin::cli::ModelOption model;
  std::vector<double> q;
  bool links = false;
};

void print_pose(const char* label, const arkin::Pose3& T) {
  const Eigen::Quaterniond r = T.quaternion();
  std::printf("%s position_m %.9f %.9f %.9f quaternion_wxyz %.9f %.9f %.9f %.9f\n", label, T.t.x(), T.t.y(), T.t.z(),
              r.w(), r.x(), r.y(), r.z());
}

int run(const Options& o) {
  using namespace arkin::kinematics;
  const BuiltModel built = o.model.load();
  if (!built.model) {
    std::fprintf(stderr, "%s", built.error_text().c_str());
    return 1;
  }
  const RobotModel& m = *built.model;
  if (static_cast<int>(o.q.size()) != m.dof) {
    std::fprintf(stderr, "arkin fk: %s has %d DOFs, got %zu joint values\n", o.model.path.c_str(), m.dof, o.q.size());
    return 1;
  }
  JointVector q(m.dof);
  for (int i = 0; i < m.dof; ++i) q[i] = o.q[static_cast<std::size_t>(i)];
  KinData data;
  if (arkin::Status st = forward_kinematics(m, data, q); !st) {
    std::fprintf(stderr, "arkin fk: %s\n", st.message());
    return 1;
  }
  tool_jacobian(m, data);
  for (int i = 0; i < m.dof; ++i) {
    const DofLimits& l = m.dof_limits[static_cast<std::size_t>(i)];
    if (q[i] < l.lower || q[i] > l.upper) std::printf("warning: %s outside its limits\n", m.dof_name(i).c_str());
  }
  print_pose("tool", data.T_world_tool);
  std::printf("manipulability %.9g\n", manipulability(m, data));
  if (o.links) {
    for (std::size_t b = 0; b < m.bodies.size(); ++b) {
      print_pose(("body " + m.bodies[b].name).c_str(), body_pose(m, data, static_cast<int>(b)));
    }
  }
  return 0;
}

arkin::cli::Action setup(CLI::App& app) {
  auto options = std::make_shared<Options>();
  arkin::cli::add_model_options(app, options->model);
  app.add_flag("--links", options->links, "also print every body frame");
  app.add_option("q", options->q, "joint values (rad | m), model DOF order")->required();
  return [options] { return run(*options); };
}

const bool registered = arkin::cli::register_command({"fk", "print the tool pose for joint values", setup});

}  // namespace arkin_fk_command
