#include "firmware_like/robot_meshes.hpp"

#include "render/stl_loader.hpp"
#include "render/vrml_loader.hpp"

namespace arkin::robot_meshes {

namespace {

bool is_stl(const std::string& path) {
  const std::size_t n = path.size();
  return n >= 4 && (path.compare(n - 4, 4, ".stl") == 0 || path.compare(n - 4, 4, ".STL") == 0);
}

}  // namespace

LoadResult load(const kinematics::RobotModel& model, render::MeshSetBuilder& builder) {
  LoadResult result;
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    const kinematics::Body& body = model.bodies[b];
    if (body.visual_file.empty()) {
      continue;
    }
    render::LoadReport report;
    if (is_stl(body.visual_file)) {
      render::StlOptions stl;
      stl.body = static_cast<std::uint16_t>(b);
      stl.T_body_file = body.T_body_visual;
      report = render::load_stl_file(body.visual_file, builder, stl);
    } else {
      report = render::load_vrml_file(body.visual_file, builder, static_cast<std::uint16_t>(b), body.T_body_visual);
    }
    result.warnings.insert(result.warnings.end(), report.warnings.begin(), report.warnings.end());
    if (!report.ok) {
      result.error = report.error;
      return result;
    }
  }
  result.ok = true;
  return result;
}

}  // namespace arkin::robot_meshes
