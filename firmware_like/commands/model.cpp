// `arkin model info M`: bodies, joints, DOF, Grübler–Kutzbach mobility and the closed-form IK structure.
// `arkin model convert robot.urdf --out robot.toml`: a URDF as the native TOML model (same FK to the last bits
// that 17 significant digits carry).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "firmware_like/command_registry.hpp"
#include "firmware_like/commands/model_option.hpp"
#include "kinematics/model_file.hpp"
#include "kinematics/model_toml_writer.hpp"

namespace arkin_model_command {  // named: `arkin` is a unity build (CMakeLists.txt)

int info(const arkin::cli::ModelOption& model) {
  using namespace arkin::kinematics;
  const BuiltModel built = model.load();
  if (!built.model) {
    std::fprintf(stderr, "%s", built.error_text().c_str());
    return 1;
  }
  const RobotModel& m = *built.model;
  std::printf("model %s (%s)\n", m.name.c_str(), m.source.c_str());
  std::printf("bodies %zu\n", m.bodies.size());
  for (const Body& b : m.bodies) {
    std::printf("  %-16s mass %.4g kg  com [%.4g %.4g %.4g] m  visual %s\n", b.name.c_str(), b.inertia.mass,
                b.inertia.com.x(), b.inertia.com.y(), b.inertia.com.z(),
                b.visual_file.empty() ? "-" : b.visual_file.c_str());
  }
  std::printf("joints %zu\n", m.joints.size());
  for (const Joint& j : m.joints) {
    const std::string parent = j.parent_body < 0 ? "world" : m.bodies[static_cast<std::size_t>(j.parent_body)].name;
    std::printf("  %-16s %-9s %s -> %s  dof %d%s%s\n", j.name.c_str(), to_string(j.type), parent.c_str(),
                m.bodies[static_cast<std::size_t>(j.child_body)].name.c_str(), j.dof_count,
                j.euler_sequence.empty() ? "" : "  euler ", j.euler_sequence.c_str());
    for (int k = j.first_dof; k < j.first_dof + j.dof_count; ++k) {
      const DofLimits& l = m.dof_limits[static_cast<std::size_t>(k)];
      std::printf("    q%d %-12s [%.4f, %.4f]  vel %.3g  acc %.3g  effort %.3g\n", k + 1, m.dof_name(k).c_str(),
                  l.lower, l.upper, l.velocity, l.acceleration, l.effort);
    }
  }
  std::printf("dof %d\n", m.dof);
  std::printf("mobility %d (Gruebler-Kutzbach: 6 (N - 1 - J) + sum f, N = %zu links with the world, J = %zu)\n",
              mobility(m), m.bodies.size() + 1, m.joints.size());
  std::printf("tool body %s\n", m.bodies[static_cast<std::size_t>(m.tool_body)].name.c_str());
  std::printf("closed-form ik %s\n", to_string(m.closed_form));
  if (m.closed_form == ClosedFormKind::kUrType) {
    // The DH chain the solver built on the axes, whatever form the file wrote (docs/KINEMATICS.md).
    const UrGeometry& g = m.ur;
    std::printf("  equivalent dh d1 %.6g a2 %.6g a3 %.6g d4 %.6g d5 %.6g d6 %.6g\n", g.d1, g.a2, g.a3, g.d4, g.d5,
                g.d6);
  }
  return 0;
}

struct ConvertOptions {
  arkin::cli::ModelOption model;
  std::string out;
  std::string tool_link;
};

int convert(const ConvertOptions& o) {
  using namespace arkin::kinematics;
  UrdfOptions urdf;
  urdf.package_paths = o.model.package_paths;
  urdf.tool_link = o.tool_link;
  UrdfDescription described = describe_model_file(o.model.path, urdf);
  if (described.errors.empty()) {
    // Refuse to write what would not load: the same checks as every other command.
    const BuiltModel built = build_model(described.description);
    described.errors = built.errors;
  }
  if (!described.errors.empty()) {
    for (const std::string& e : described.errors) std::fprintf(stderr, "%s\n", e.c_str());
    return 1;
  }
  const std::string folder = std::filesystem::path(o.out).parent_path().string();
  std::ofstream out(o.out);
  out << model_toml_text(described.description, folder.empty() ? "." : folder);
  if (!out.flush()) {
    std::fprintf(stderr, "arkin model convert: cannot write %s\n", o.out.c_str());
    return 1;
  }
  std::printf("wrote %s: %zu bodies, %zu joints\n", o.out.c_str(), described.description.bodies.size(),
              described.description.joints.size());
  return 0;
}

arkin::cli::Action setup(CLI::App& app) {
  auto model = std::make_shared<arkin::cli::ModelOption>();
  CLI::App* info_command = app.add_subcommand("info", "print bodies, joints, DOF and mobility of a model");
  info_command->add_option("model", model->path, arkin::cli::kModelHelp)->required()->check(CLI::ExistingFile);
  arkin::cli::add_package_path_option(*info_command, *model);
  auto conversion = std::make_shared<ConvertOptions>();
  CLI::App* convert_command = app.add_subcommand("convert", "write a URDF as the native TOML model");
  convert_command->add_option("model", conversion->model.path, "URDF file")->required()->check(CLI::ExistingFile);
  arkin::cli::add_package_path_option(*convert_command, conversion->model);
  convert_command->add_option("--out", conversion->out, "TOML model to write")->required();
  convert_command->add_option("--tool-link", conversion->tool_link, "link that carries the tool (default: deepest)");
  app.require_subcommand(1);
  return [model, info_command, conversion, convert_command] {
    if (info_command->parsed()) return info(*model);
    if (convert_command->parsed()) return convert(*conversion);
    return 2;
  };
}

const bool registered = arkin::cli::register_command({"model", "inspect robot models", setup});

}  // namespace arkin_model_command
