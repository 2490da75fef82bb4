#include "kinematics/robot_model.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <functional>
#include <map>
#include <sstream>

#include "kinematics/ik_closed_form.hpp"
#include "kinematics/ik_numerical.hpp"

namespace arkin::kinematics {

const char* to_string(JointType type) noexcept {
  switch (type) {
    case JointType::kRevolute: return "revolute";
    case JointType::kPrismatic: return "prismatic";
    case JointType::kSpherical: return "spherical";
    case JointType::kFixed: return "fixed";
  }
  return "unknown";
}

int dof_count(JointType type) noexcept {
  switch (type) {
    case JointType::kRevolute:
    case JointType::kPrismatic: return 1;
    case JointType::kSpherical: return 3;
    case JointType::kFixed: return 0;
  }
  return 0;
}

const char* to_string(ClosedFormKind kind) noexcept {
  switch (kind) {
    case ClosedFormKind::kNone: return "none";
    case ClosedFormKind::kSphericalWrist: return "spherical wrist (3 axes: 1 perpendicular to 2, 2 parallel to 3)";
    case ClosedFormKind::kUrType: return "UR type (axes 2, 3, 4 parallel)";
  }
  return "unknown";
}

JointVector RobotModel::lower() const {
  JointVector out(dof);
  for (int i = 0; i < dof; ++i) out[i] = dof_limits[static_cast<std::size_t>(i)].lower;
  return out;
}
JointVector RobotModel::upper() const {
  JointVector out(dof);
  for (int i = 0; i < dof; ++i) out[i] = dof_limits[static_cast<std::size_t>(i)].upper;
  return out;
}
JointVector RobotModel::mid_limits() const {
  return 0.5 * (lower() + upper());
}

int RobotModel::body_index(const std::string& body_name) const {
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    if (bodies[i].name == body_name) return static_cast<int>(i);
  }
  return -1;
}
int RobotModel::joint_index(const std::string& joint_name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == joint_name) return static_cast<int>(i);
  }
  return -1;
}
std::string RobotModel::dof_name(int dof_index) const {
  const Joint& joint = joints[static_cast<std::size_t>(dof_joint[static_cast<std::size_t>(dof_index)])];
  if (joint.dof_count == 1) return joint.name;
  return joint.name + "." + std::to_string(dof_index - joint.first_dof + 1);
}

int mobility(const ModelDescription& description) noexcept {
  const int links = static_cast<int>(description.bodies.size()) + 1;  // + the world
  const int joints = static_cast<int>(description.joints.size());
  int freedoms = 0;
  for (const JointDescription& joint : description.joints) freedoms += dof_count(joint.type);
  return 6 * (links - 1 - joints) + freedoms;
}

int mobility(const RobotModel& model) noexcept {
  const int links = static_cast<int>(model.bodies.size()) + 1;
  const int joints = static_cast<int>(model.joints.size());
  int freedoms = 0;
  for (const Joint& joint : model.joints) freedoms += joint.dof_count;
  return 6 * (links - 1 - joints) + freedoms;
}

std::string BuiltModel::error_text() const {
  std::string out;
  for (const std::string& e : errors) out += e + "\n";
  return out;
}

SignedPermutation make_signed_permutation(const std::array<int, 3>& column,
                                          const std::array<double, 3>& sign) noexcept {
  SignedPermutation P;
  P.column = column;
  P.sign = sign;
  std::array<double, 3> sign_of{};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto a = static_cast<std::size_t>(column[i]);
    P.row_of[a] = i;
    sign_of[a] = sign[i];
  }
  P.sign_xy = sign_of[0] * sign_of[1];
  P.sign_xz = sign_of[0] * sign_of[2];
  P.sign_yz = sign_of[1] * sign_of[2];
  return P;
}

namespace {

std::string format_number(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

// Physically valid inertia: symmetric, principal moments >= 0, each <= the sum of the other two.
// Bounds of a body's mass (kg) and inertia components (kg m^2): far beyond any robot, and far below where the
// dynamics' products overflow.
constexpr double kMaxMass = 1e5;
constexpr double kMaxInertia = 1e7;

std::string inertia_problem(const Eigen::Matrix3d& inertia) {
  if (!inertia.allFinite()) return "expected finite inertia components";
  if (inertia.cwiseAbs().maxCoeff() > kMaxInertia) {
    return "components up to " + format_number(kMaxInertia) + " kg m^2 (a body of " + format_number(kMaxMass) +
           " kg and 10 m), got " + format_number(inertia.cwiseAbs().maxCoeff());
  }
  if ((inertia - inertia.transpose()).cwiseAbs().maxCoeff() > 1e-12) return "expected a symmetric inertia tensor";
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia);
  const Eigen::Vector3d& m = solver.eigenvalues();
  const double scale = std::max(1e-12, m.cwiseAbs().maxCoeff());
  if (m.minCoeff() < -1e-9 * scale) {
    return "expected a positive semi-definite inertia, principal moments are " + format_number(m[0]) + ", " +
           format_number(m[1]) + ", " + format_number(m[2]);
  }
  if (m[0] + m[1] < m[2] - 1e-9 * scale) {
    return "principal moments " + format_number(m[0]) + ", " + format_number(m[1]) + ", " + format_number(m[2]) +
           " violate the triangle inequality (no rigid body has them)";
  }
  return {};
}

bool is_unit(const Eigen::Vector3d& axis) {
  return axis.allFinite() && std::abs(axis.norm() - 1.0) <= 1e-6;
}

bool valid_euler_sequence(const std::string& s) {
  if (s.size() != 3) return false;
  for (char c : s) {
    if (c != 'X' && c != 'Y' && c != 'Z') return false;
  }
  return s[0] != s[1] && s[1] != s[2];
}

Eigen::Vector3d euler_axis(char c) {
  return c == 'X' ? Eigen::Vector3d::UnitX() : (c == 'Y' ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ());
}

// A rotation whose z axis is the unit `axis`: exact for the six signed coordinate axes, so the factored
// transforms of the usual joints carry no extra rounding.
Eigen::Matrix3d axis_frame(const Eigen::Vector3d& axis) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;  // (e_i, e_j, e_k) is right-handed
    if (std::abs(axis[k]) != 1.0 || axis[i] != 0.0 || axis[j] != 0.0) continue;
    A.setZero();
    A(i, 0) = 1.0;
    A(j, 1) = axis[k];
    A(k, 2) = axis[k];
    return A;
  }
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
}

// R as a signed permutation, when every entry is within 1e-14 of 0 or +-1.
std::optional<SignedPermutation> as_signed_permutation(const Eigen::Matrix3d& R) {
  constexpr double kRounding = 1e-14;
  std::array<int, 3> columns{};
  std::array<double, 3> signs{};
  std::array<bool, 3> taken{};
  for (int i = 0; i < 3; ++i) {
    int column = -1;
    for (int j = 0; j < 3; ++j) {
      if (std::abs(R(i, j)) <= kRounding) continue;
      if (column >= 0 || std::abs(std::abs(R(i, j)) - 1.0) > kRounding) return std::nullopt;
      column = j;
    }
    if (column < 0 || taken[static_cast<std::size_t>(column)]) return std::nullopt;
    taken[static_cast<std::size_t>(column)] = true;
    columns[static_cast<std::size_t>(i)] = column;
    signs[static_cast<std::size_t>(i)] = R(i, column) > 0.0 ? 1.0 : -1.0;
  }
  return make_signed_permutation(columns, signs);
}

bool is_identity(const Pose3& T) {
  return T.matrix() == Eigen::Matrix4d::Identity();
}

// The body's inertia about its segment's axis frame origin, in the axis frame (needs T_axis_child).
void set_inertia(Segment& segment, const BodyInertia& inertia) {
  const double m = inertia.mass;
  const Eigen::Vector3d c = segment.T_axis_child * inertia.com;
  const Eigen::Matrix3d& R = segment.T_axis_child.R;
  segment.inertia.mass = m;
  segment.inertia.h = m * c;
  segment.inertia.I =
      R * inertia.inertia * R.transpose() + m * (c.dot(c) * Eigen::Matrix3d::Identity() - c * c.transpose());
}

}  // namespace

BuiltModel build_model(const ModelDescription& d) {
  BuiltModel out;
  auto& errors = out.errors;
  const std::string file = d.source.empty() ? std::string("model") : d.source;
  auto error = [&](const std::string& where, const std::string& problem) {
    errors.push_back((where.empty() ? file : where) + ": " + problem);
  };

  if (d.bodies.empty()) error(file, "robot: expected at least one [[body]]");
  if (d.bodies.size() > limits::kMaxBodies) {
    error(file, "robot: " + std::to_string(d.bodies.size()) + " bodies exceed the capacity of " +
                    std::to_string(limits::kMaxBodies) + " (limits::kMaxBodies)");
  }
  if (!d.gravity.allFinite()) error(file, "robot.gravity: expected three finite numbers");

  std::map<std::string, int> body_by_name;
  for (std::size_t i = 0; i < d.bodies.size(); ++i) {
    const BodyDescription& b = d.bodies[i];
    if (b.name.empty() || b.name == "world") {
      error(b.where, "name: expected a non-empty body name other than \"world\"");
    } else if (!body_by_name.emplace(b.name, static_cast<int>(i)).second) {
      error(b.where, "name: duplicate body name \"" + b.name + "\"");
    }
    if (!(b.inertia.mass > 0.0) || !std::isfinite(b.inertia.mass)) {
      error(b.where, "mass: expected a positive number, got " + format_number(b.inertia.mass));
    } else if (b.inertia.mass > kMaxMass) {
      // Past any robot link (a heavy industrial arm's links weigh well under a tonne): the dynamics would overflow.
      error(b.where, "mass: expected at most " + format_number(kMaxMass) + " kg, got " + format_number(b.inertia.mass));
    }
    if (!b.inertia.com.allFinite()) error(b.where, "com: expected three finite numbers");
    if (std::string p = inertia_problem(b.inertia.inertia); !p.empty()) error(b.where, "inertia: " + p);
  }

  int total_dof = 0;
  std::vector<int> parent_joint_of_body(d.bodies.size(), -1);
  std::map<std::string, int> joint_by_name;
  for (std::size_t j = 0; j < d.joints.size(); ++j) {
    const JointDescription& jd = d.joints[j];
    if (jd.name.empty()) error(jd.where, "name: expected a non-empty joint name");
    if (!joint_by_name.emplace(jd.name, static_cast<int>(j)).second) {
      error(jd.where, "name: duplicate joint name \"" + jd.name + "\"");
    }
    if (jd.parent != "world" && body_by_name.count(jd.parent) == 0) {
      error(jd.where, "parent: no body named \"" + jd.parent + "\" (nor \"world\")");
    }
    auto child = body_by_name.find(jd.child);
    if (child == body_by_name.end()) {
      error(jd.where, "child: no body named \"" + jd.child + "\"");
    } else {
      int& pj = parent_joint_of_body[static_cast<std::size_t>(child->second)];
      if (pj >= 0) {
        error(jd.where, "child: body \"" + jd.child + "\" already has parent joint \"" +
                            d.joints[static_cast<std::size_t>(pj)].name +
                            "\"; a body has one parent (closed kinematic loops are not supported)");
      } else {
        pj = static_cast<int>(j);
      }
    }
    if (jd.child == jd.parent) error(jd.where, "child: a joint cannot connect body \"" + jd.child + "\" to itself");
    if (!jd.T_parent_joint.is_finite() || !jd.T_joint_child.is_finite()) error(jd.where, "origin: expected finite");
    if ((jd.type == JointType::kRevolute || jd.type == JointType::kPrismatic) && !is_unit(jd.axis)) {
      error(jd.where, "axis: expected a unit vector, got norm " + format_number(jd.axis.norm()));
    }
    if (jd.type == JointType::kSpherical && !valid_euler_sequence(jd.euler_sequence)) {
      error(jd.where, "euler: expected three of X, Y, Z with no axis repeated in a row (e.g. \"ZYZ\"), got \"" +
                          jd.euler_sequence + "\"");
    }
    const int n = dof_count(jd.type);
    total_dof += n;
    if (static_cast<int>(jd.limits.size()) != n) {
      error(jd.where, "limits: expected " + std::to_string(n) + " DOF limits, got " + std::to_string(jd.limits.size()));
    }
    for (const DofLimits& l : jd.limits) {
      if (!(l.lower < l.upper)) {
        error(jd.where,
              "limits: expected lower < upper, got " + format_number(l.lower) + " >= " + format_number(l.upper));
      }
      if (!(l.velocity > 0) || !(l.acceleration > 0) || !(l.effort > 0)) {
        error(jd.where, "limits: expected positive velocity, acceleration and effort limits");
      }
    }
    if (!(jd.armature >= 0.0) || !std::isfinite(jd.armature)) {
      error(jd.where, "armature: expected a number >= 0, got " + format_number(jd.armature));
    } else if (jd.type == JointType::kSpherical && !(jd.armature > 0.0)) {
      error(jd.where,
            "armature: a spherical joint needs armature > 0 (rotor inertia): at its middle angle 0 the "
            "first and third axes align and the mass matrix would be singular");
    }
    if (!(jd.damping >= 0.0) || !std::isfinite(jd.damping)) {
      error(jd.where, "damping: expected a number >= 0, got " + format_number(jd.damping));
    }
  }
  if (total_dof > kMaxDof) {
    error(file, "robot: " + std::to_string(total_dof) + " degrees of freedom exceed the capacity of " +
                    std::to_string(kMaxDof) + " (limits::kMaxJoints)");
  }
  for (std::size_t i = 0; i < d.bodies.size(); ++i) {
    if (parent_joint_of_body[i] < 0) {
      error(d.bodies[i].where, "body \"" + d.bodies[i].name +
                                   "\" is not connected: no joint has it as child (attach it to \"world\" with a "
                                   "fixed joint)");
    }
  }
  if (!errors.empty()) return out;

  // Cycles: from every body, the parent chain must reach the world within (bodies) steps.
  for (std::size_t i = 0; i < d.bodies.size(); ++i) {
    int body = static_cast<int>(i);
    std::string path = d.bodies[i].name;
    std::size_t steps = 0;
    while (body >= 0 && steps <= d.bodies.size()) {
      const JointDescription& jd =
          d.joints[static_cast<std::size_t>(parent_joint_of_body[static_cast<std::size_t>(body)])];
      body = jd.parent == "world" ? -1 : body_by_name[jd.parent];
      if (body >= 0) path += " <- " + jd.parent;
      ++steps;
    }
    if (body >= 0) {
      const JointDescription& jd = d.joints[static_cast<std::size_t>(parent_joint_of_body[i])];
      error(jd.where, "parent: kinematic cycle (" + path + "...): every chain must start at \"world\"");
      return out;
    }
  }

  RobotModel m;
  m.name = d.name;
  m.source = d.source;
  m.gravity = d.gravity;
  m.dof = total_dof;
  m.bodies.resize(d.bodies.size());
  for (std::size_t i = 0; i < d.bodies.size(); ++i) {
    m.bodies[i].name = d.bodies[i].name;
    m.bodies[i].inertia = d.bodies[i].inertia;
    m.bodies[i].visual_file = d.bodies[i].visual_file;
    m.bodies[i].T_body_visual = d.bodies[i].T_body_visual;
    m.bodies[i].collision_radius = d.bodies[i].collision_radius;
    m.bodies[i].visuals = d.bodies[i].visuals;
  }

  // Depth-first from the world, children in file order: segments and DOFs come out topologically sorted.
  std::vector<std::vector<int>> children_of(d.bodies.size() + 1);  // index 0 = world, body i at i + 1
  for (std::size_t j = 0; j < d.joints.size(); ++j) {
    const int parent = d.joints[j].parent == "world" ? 0 : body_by_name[d.joints[j].parent] + 1;
    children_of[static_cast<std::size_t>(parent)].push_back(static_cast<int>(j));
  }
  std::vector<int> segment_of_body(d.bodies.size(), -1);
  int next_dof = 0;
  std::function<void(int, int)> visit = [&](int parent_node, int root_segment) {
    for (int j : children_of[static_cast<std::size_t>(parent_node)]) {
      int parent_segment = root_segment;
      const JointDescription& jd = d.joints[static_cast<std::size_t>(j)];
      Joint joint;
      joint.name = jd.name;
      joint.type = jd.type;
      joint.parent_body = parent_node - 1;
      joint.child_body = body_by_name[jd.child];
      joint.first_dof = next_dof;
      joint.dof_count = dof_count(jd.type);
      joint.euler_sequence = jd.euler_sequence;
      joint.first_segment = static_cast<int>(m.segments.size());
      const int joint_index = static_cast<int>(m.joints.size());

      auto add_segment = [&](SegmentMotion motion, const Eigen::Vector3d& axis, const Pose3& origin, const Pose3& tip,
                             int body, const DofLimits* lim) {
        Segment s;
        s.parent = parent_segment;
        s.motion = motion;
        s.axis = axis.normalized();  // within 1e-6 of unit by the checks above: make it exact
        s.T_parent_joint = origin;
        s.T_joint_child = tip;
        s.body = body;
        s.joint = joint_index;
        s.identity_origin = is_identity(origin);
        s.identity_tip = is_identity(tip);
        s.unturned_origin = origin.R == Eigen::Matrix3d::Identity();
        s.z_axis = motion == SegmentMotion::kRevolute && s.axis == Eigen::Vector3d::UnitZ();
        Pose3 T_parent_axis = origin * tip;  // fixed: the axis frame is the child frame
        if (motion != SegmentMotion::kFixed) {
          const Eigen::Matrix3d A = axis_frame(s.axis);
          T_parent_axis = {origin.R * A, origin.t};
          s.T_axis_child = Pose3{A.transpose(), Eigen::Vector3d::Zero()} * tip;
          s.T_joint_axis = {A, Eigen::Vector3d::Zero()};
          s.subspace_index = motion == SegmentMotion::kRevolute ? 2 : 5;
        } else {
          s.T_joint_axis = tip;
        }
        s.T_parent_axis_zero = parent_segment < 0
                                   ? T_parent_axis
                                   : m.segments[static_cast<std::size_t>(parent_segment)].T_axis_child * T_parent_axis;
        s.axis_origin_permutation = as_signed_permutation(s.T_parent_axis_zero.R);
        s.fixed_to_world = motion == SegmentMotion::kFixed &&
                           (parent_segment < 0 || m.segments[static_cast<std::size_t>(parent_segment)].fixed_to_world);
        if (body >= 0) set_inertia(s, d.bodies[static_cast<std::size_t>(body)].inertia);
        if (motion != SegmentMotion::kFixed) {
          s.dof = next_dof;
          const auto k = static_cast<std::size_t>(next_dof);
          m.dof_limits[k] = *lim;
          m.damping[k] = jd.damping;
          m.armature[k] = jd.armature;
          m.dof_segment[k] = static_cast<int>(m.segments.size());
          m.dof_joint[k] = joint_index;
          ++next_dof;
        }
        parent_segment = static_cast<int>(m.segments.size());
        (void)m.segments.push_back(s);
      };
      const int child_body = body_by_name[jd.child];
      switch (jd.type) {
        case JointType::kRevolute:
          add_segment(SegmentMotion::kRevolute, jd.axis, jd.T_parent_joint, jd.T_joint_child, child_body,
                      &jd.limits[0]);
          break;
        case JointType::kPrismatic:
          add_segment(SegmentMotion::kPrismatic, jd.axis, jd.T_parent_joint, jd.T_joint_child, child_body,
                      &jd.limits[0]);
          break;
        case JointType::kFixed:
          add_segment(SegmentMotion::kFixed, Eigen::Vector3d::UnitZ(), jd.T_parent_joint, jd.T_joint_child, child_body,
                      nullptr);
          break;
        case JointType::kSpherical:
          // Three intersecting axes: the inner two frames are massless and sit at the joint origin.
          add_segment(SegmentMotion::kRevolute, euler_axis(jd.euler_sequence[0]), jd.T_parent_joint, Pose3::identity(),
                      -1, &jd.limits[0]);
          add_segment(SegmentMotion::kRevolute, euler_axis(jd.euler_sequence[1]), Pose3::identity(), Pose3::identity(),
                      -1, &jd.limits[1]);
          add_segment(SegmentMotion::kRevolute, euler_axis(jd.euler_sequence[2]), Pose3::identity(), jd.T_joint_child,
                      child_body, &jd.limits[2]);
          break;
      }
      joint.last_segment = parent_segment;
      segment_of_body[static_cast<std::size_t>(child_body)] = parent_segment;
      m.bodies[static_cast<std::size_t>(child_body)].segment = parent_segment;
      m.joints.push_back(joint);
      visit(child_body + 1, parent_segment);
    }
  };
  visit(0, -1);

  // Tool: the named body, or the deepest body (last one on ties).
  if (d.tool_body.empty()) {
    int best_depth = -1;
    for (std::size_t b = 0; b < m.bodies.size(); ++b) {
      int depth = 0;
      for (int s = m.bodies[b].segment; s >= 0; s = m.segments[static_cast<std::size_t>(s)].parent) ++depth;
      if (depth >= best_depth) {
        best_depth = depth;
        m.tool_body = static_cast<int>(b);
      }
    }
  } else {
    m.tool_body = m.body_index(d.tool_body);
    if (m.tool_body < 0) {
      error(file, "tool.body: no body named \"" + d.tool_body + "\"");
      return out;
    }
  }
  if (!d.T_body_tool.is_finite()) {
    error(file, "tool: expected a finite tool offset");
    return out;
  }
  m.T_body_tool = d.T_body_tool;
  m.tool_collision_radius = d.tool_collision_radius;
  m.tool_segment = m.bodies[static_cast<std::size_t>(m.tool_body)].segment;
  for (int s = m.tool_segment; s >= 0; s = m.segments[static_cast<std::size_t>(s)].parent) {
    const int dof = m.segments[static_cast<std::size_t>(s)].dof;
    if (dof >= 0) m.dof_moves_tool[static_cast<std::size_t>(dof)] = true;
  }

  detect_closed_form(m);
  m.ik_seeds = build_ik_seed_table(m);
  out.model = std::move(m);
  return out;
}

}  // namespace arkin::kinematics
