// RobotModel: the immutable description of a robot, built once at start-up.
//
// Frames: "world" is the ground. Every body has a frame; inertia, centre of mass and visual geometry are
// expressed in it. A joint connects a parent body (or the world) to a child body:
//   T_parent_child(q) = T_parent_joint * motion(axis, q) * T_joint_child
// where T_parent_joint is the joint's origin, motion is a rotation about (revolute) or a translation along
// (prismatic) the unit axis given in the joint frame, and T_joint_child is identity unless the joint was
// given in Denavit-Hartenberg form (then T_joint_child = KDL Frame::DH(a, alpha, d, theta) =
// Rz(theta) Tz(d) Tx(a) Rx(alpha) and the axis is z). A spherical joint is three revolute DOFs about the
// joint frame's axes in its Euler sequence (e.g. "ZYZ"), all through the joint origin.
//
// Algorithms do not walk joints but *segments*: one per DOF or fixed joint, in topological order
// (parent before child), each with at most one DOF. Spherical joints expand to three segments whose
// first two carry no mass. Units: m, rad, kg, kg m^2, N, N m.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "base/pose.hpp"
#include "base/static_vector.hpp"
#include "kinematics/joint_vector.hpp"
#include "kinematics/visual_geometry.hpp"

namespace arkin::kinematics {

enum class JointType : std::uint8_t { kRevolute, kPrismatic, kSpherical, kFixed };
const char* to_string(JointType type) noexcept;
// Degrees of freedom of a joint type (spherical 3, fixed 0).
int dof_count(JointType type) noexcept;

// Limits of one DOF: position rad|m, velocity rad/s|m/s, acceleration rad/s^2|m/s^2, effort N m|N.
struct DofLimits {
  double lower = -3.141592653589793;
  double upper = 3.141592653589793;
  double velocity = 1e9;
  double acceleration = 1e9;
  double effort = 1e9;
  // The defaults stand for "none given": a model without an effort limit keeps 1e9.
  [[nodiscard]] bool has_effort_limit() const noexcept { return effort < 1e8; }
};

// Rigid-body inertia in the body frame: mass (kg), centre of mass (m), inertia tensor about the centre
// of mass (kg m^2).
struct BodyInertia {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

// ---- Start-up description: what loaders fill in, what build_model() checks. ----
struct BodyDescription {
  std::string name;
  BodyInertia inertia;
  std::string visual_file;         // empty: no geometry. Resolved against the model file's folder by loaders.
  Pose3 T_body_visual;             // geometry placement in the body frame
  double collision_radius = -1.0;  // m, radius of the body's interference capsule; < 0: not given
  std::string where;               // "file:line" for error messages
  // What the renderer draws instead of visual_file when not empty (URDF visuals, scaled or coloured meshes,
  // primitives; kinematics/visual_geometry.hpp); visual_file then names the first mesh, for display.
  std::vector<VisualGeometry> visuals;
};

struct JointDescription {
  std::string name;
  JointType type = JointType::kRevolute;
  std::string parent;  // body name or "world"
  std::string child;   // body name
  Pose3 T_parent_joint;
  Pose3 T_joint_child;                              // identity unless DH
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // revolute / prismatic, joint frame, unit
  std::string euler_sequence;                       // spherical: three letters of XYZ, no two equal in a row
  std::vector<DofLimits> limits;                    // one per DOF
  double damping = 0.0;                             // viscous friction per DOF, N m s/rad | N s/m
  // Reflected rotor inertia per DOF (kg m^2 | kg), added to the mass matrix diagonal. Required > 0 for a
  // spherical joint: its Euler axes 1 and 3 align at the middle angle 0, where without rotor inertia the
  // split between them moves no mass and the mass matrix is singular.
  double armature = 0.0;
  std::string where;
};

struct ModelDescription {
  std::string name;
  std::string source;                        // file it came from
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  // m/s^2 in world
  std::vector<BodyDescription> bodies;
  std::vector<JointDescription> joints;
  std::string tool_body;  // empty: the last body of the longest chain
  Pose3 T_body_tool;
  double tool_collision_radius = -1.0;  // m, sphere at the tool frame origin for interference; < 0: none
};

// ---- The built model. ----
enum class SegmentMotion : std::uint8_t { kRevolute, kPrismatic, kFixed };

// A rigid-body inertia about a frame's origin, in that frame: mass (kg), first moment h = m c (kg m),
// rotational inertia I_o (kg m^2). A composite of rigid bodies is one too.
struct RigidInertia {
  double mass = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
};

// A rotation whose rows are signed unit vectors: R(i, column[i]) = sign[i], every other entry 0.
struct SignedPermutation {
  std::array<int, 3> column{0, 1, 2};
  std::array<double, 3> sign{1.0, 1.0, 1.0};
  // The same read by columns, R(row_of[a], a) = sign[row_of[a]], and the signs that P X P^T gives X's entries
  // (0, 1), (0, 2) and (1, 2): sign_xy = sign[row_of[0]] sign[row_of[1]], and so on.
  std::array<std::size_t, 3> row_of{0, 1, 2};
  double sign_xy = 1.0;
  double sign_xz = 1.0;
  double sign_yz = 1.0;
};
// The signed permutation with R(i, column[i]) = sign[i] (column: a permutation of 0, 1, 2; sign: +-1).
SignedPermutation make_signed_permutation(const std::array<int, 3>& column, const std::array<double, 3>& sign) noexcept;

struct Segment {
  int parent = -1;  // segment index, -1 = world
  SegmentMotion motion = SegmentMotion::kFixed;
  int dof = -1;  // DOF index, -1 when fixed
  Pose3 T_parent_joint;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // joint frame, unit
  Pose3 T_joint_child;
  int body = -1;   // body whose frame is this segment's child frame; -1 for a spherical joint's inner frames
  int joint = -1;  // declared joint it belongs to
  bool identity_origin = false;  // T_parent_joint == identity (DH joints): its product is skipped
  bool identity_tip = false;     // T_joint_child == identity (non-DH joints)
  bool z_axis = false;           // a revolute joint about exactly (0, 0, 1): FK mixes two columns
  bool unturned_origin = false;  // T_parent_joint.R == identity (an origin that only moves): FK skips its rotation
  // The dynamics work in each segment's *axis frame*: its joint frame turned by a constant rotation A so
  // that z is the joint axis (a fixed segment's axis frame is its child frame). There a DOF's motion
  // subspace is the unit vector e_z (revolute) or the linear e_z (prismatic), and the axis frame after
  // the motion is T_parent_axis_zero * Rz(q) (revolute) or * Tz(q) (prismatic).
  Pose3 T_parent_axis_zero;  // axis frame at q = 0 in the parent segment's axis frame (or the world)
  // T_parent_axis_zero.R as a signed permutation, when it is one (to 1e-14: DH twists of +-pi/2 leave 6e-17 for 0),
  // as in DH and URDF arms: ABA then turns a revolute segment's articulated inertia through Rz(q) alone and permutes
  // its entries.
  std::optional<SignedPermutation> axis_origin_permutation;
  Pose3 T_axis_child;           // child frame in the axis frame, A^T T_joint_child (identity when fixed)
  Pose3 T_joint_axis;           // axis frame in the joint frame after its motion: A (T_joint_child when fixed)
  int subspace_index = -1;      // 2 revolute, 5 prismatic: the spatial component the DOF moves; -1 fixed
  bool fixed_to_world = false;  // no DOF at or above it: it never moves, and nothing moves it
  RigidInertia inertia;         // about the axis frame's origin, in the axis frame
};

struct Body {
  std::string name;
  BodyInertia inertia;
  std::string visual_file;
  Pose3 T_body_visual;
  double collision_radius = -1.0;  // m (see kinematics/link_proxies.hpp); < 0: not given
  int segment = -1;
  // As BodyDescription::visuals.
  std::vector<VisualGeometry> visuals;
};

struct Joint {
  std::string name;
  JointType type = JointType::kRevolute;
  int parent_body = -1;  // -1 = world
  int child_body = -1;
  int first_dof = 0;
  int dof_count = 0;
  int first_segment = 0;
  int last_segment = 0;  // its child frame is the child body's frame
  std::string euler_sequence;
};

// What closed-form IK this model admits (detected and verified at build time).
enum class ClosedFormKind : std::uint8_t { kNone, kSphericalWrist, kUrType };
const char* to_string(ClosedFormKind kind) noexcept;

enum class WristAxes : std::uint8_t { kSkewed, kProperEuler, kTaitBryan };

// Geometry for the spherical-wrist solver, product-of-exponentials form at q = 0, world frame.
// All in the world frame at q = 0.
struct SphericalWristGeometry {
  std::array<Eigen::Vector3d, 6> axis;                             // unit joint axes
  Eigen::Vector3d axis1_point = Eigen::Vector3d::Zero();           // a point on axis 1
  Eigen::Vector3d wrist_centre_in_tool = Eigen::Vector3d::Zero();  // constant for all q
  // The arm's plane: axis 1 x axis 2 and axis 1 span it; the wrist centre's offset along axis 2 out of it.
  Eigen::Vector3d plane_normal = Eigen::Vector3d::Zero();
  double shoulder_offset = 0.0;
  // In that plane: axis 2's point from axis 1's, the links from axis 2 to axis 3 (a) and axis 3 to the centre (b).
  Eigen::Vector2d o2 = Eigen::Vector2d::Zero(), a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
  double ab = 0.0, elbow_offset = 0.0;  // |a| |b|, the angle from a to b
  double axis3_sign = 1.0;              // axis 3 = axis3_sign * axis 2
  // Skewed wrists (below): a direction normal to axis 6, where axis 6 turns it fixes q6; axis 6 and it in the tool
  // frame at q = 0.
  Eigen::Vector3d x6 = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis6_in_tool = Eigen::Vector3d::Zero(), x6_in_tool = Eigen::Vector3d::Zero();
  // Axis 4 normal to axis 5 (every Euler sequence of a spherical joint): in the basis e1 = axis 5 x axis 4,
  // e2 = axis 5, e3 = axis 4 the wrist's rotation is Rz(q4) Ry(q5) Rz(+-q6) when axis 6 is +-e3 at q = 0 (proper
  // Euler, as ZYZ) or Rz(q4) Ry(q5) Rx(+-q6) when it is +-e1 (Tait-Bryan, as ZYX). Other wrists are skewed.
  WristAxes wrist_axes = WristAxes::kSkewed;
  std::array<Eigen::Vector3d, 3> basis{};              // e1, e2, e3
  std::array<Eigen::Vector3d, 3> basis_in_tool{};      // the same directions in the tool frame at q = 0
  std::array<Eigen::Vector3d, 3> basis_cross_axis2{};  // e_i x axis 2 and e_i . axis 2: the elbow's turn
  std::array<double, 3> basis_along_axis2{};
  double axis6_sign = 1.0;  // axis 6 = axis6_sign * e3 (proper Euler) or e1 (Tait-Bryan) at q = 0
};

// Geometry for the UR-type solver: the equivalent standard DH chain (alpha = [pi/2, 0, 0, pi/2, -pi/2, 0], a1 = a4 =
// a5 = a6 = d2 = d3 = 0) with lengths d1, a2, a3, d4, d5, d6, derived at load from the joint axes at q = 0 (lines),
// whatever form the model was written in. DH angle i = joint_sign[i] * q_i + theta_offset[i].
struct UrGeometry {
  double d1 = 0, a2 = 0, a3 = 0, d4 = 0, d5 = 0, d6 = 0;
  std::array<double, 6> theta_offset{};
  std::array<double, 6> joint_sign{1.0, 1.0, 1.0, 1.0, 1.0, 1.0};  // +-1: the DH z axis along or against the axis
  Pose3 T_base_world;                                              // DH frame 0 (on axis 1) in the world, inverted
  Pose3 T_tool_flange;                                             // DH frame 6 (on axis 6) in the tool frame
};

struct IkSeedTable;  // kinematics/ik_numerical.hpp

struct RobotModel {
  std::string name;
  std::string source;
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};
  StaticVector<Segment, kMaxSegments> segments;
  std::vector<Body> bodies;  // start-up containers, only read after build
  std::vector<Joint> joints;
  int dof = 0;
  std::array<DofLimits, limits::kMaxJoints> dof_limits{};
  std::array<double, limits::kMaxJoints> damping{};
  std::array<double, limits::kMaxJoints> armature{};
  std::array<int, limits::kMaxJoints> dof_segment{};
  std::array<int, limits::kMaxJoints> dof_joint{};
  int tool_segment = 0;
  Pose3 T_body_tool;  // tool frame in the tool body's frame
  int tool_body = 0;
  double tool_collision_radius = -1.0;                    // m, interference sphere at the tool origin; < 0: none
  std::array<bool, limits::kMaxJoints> dof_moves_tool{};  // DOF lies on the path world -> tool
  ClosedFormKind closed_form = ClosedFormKind::kNone;
  SphericalWristGeometry wrist;
  UrGeometry ur;
  // Tool poses of the numerical IK's restart points, built by build_model (shared by copies; null: Halton order).
  std::shared_ptr<const IkSeedTable> ik_seeds;

  [[nodiscard]] JointVector lower() const;
  [[nodiscard]] JointVector upper() const;
  [[nodiscard]] JointVector mid_limits() const;
  [[nodiscard]] JointVector zero() const { return JointVector::Zero(dof); }
  // -1 when absent.
  [[nodiscard]] int body_index(const std::string& body_name) const;
  [[nodiscard]] int joint_index(const std::string& joint_name) const;
  // "shoulder" for a 1-DOF joint, "wrist.2" for the second DOF of a spherical joint (1-based).
  [[nodiscard]] std::string dof_name(int dof_index) const;
};

// Grübler–Kutzbach mobility of the declared mechanism: 6 (N - 1 - J) + sum f_i, N counting the world.
int mobility(const ModelDescription& description) noexcept;
int mobility(const RobotModel& model) noexcept;

struct BuiltModel {
  std::optional<RobotModel> model;
  std::vector<std::string> errors;  // each "file:line: key: problem"; non-empty when model is empty
  [[nodiscard]] std::string error_text() const;
};

// Checks the description (tree shape, names, masses, inertia validity, unit axes, limits, capacities),
// orders the segments, detects and verifies a closed-form IK structure.
BuiltModel build_model(const ModelDescription& description);

}  // namespace arkin::kinematics
