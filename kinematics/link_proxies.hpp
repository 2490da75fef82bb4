// Link collision proxies: each body of a RobotModel as a capsule (a segment plus a radius), and the tool
// as an optional sphere, for the interference check against real obstacles (kinematics/interference.hpp).
//
// A body's capsule runs from its frame origin to its child body's frame origin (the child farthest from
// it at q = 0 when it has several); the tool body's capsule without a child runs to the tool frame origin;
// any other leaf body is a sphere at its origin. The end points are read from forward kinematics each
// frame (world positions of the two frames), so the capsule follows prismatic and DH joints too.
//
// Radius (m), first that applies: the body's `collision_radius` in the model TOML; a radius fitted at
// start-up to visual bounds given by the caller (the smallest capsule about the segment, at q = 0, that
// holds the body-frame box: the distance of its farthest corner from the segment); the default radius.
// The tool sphere's radius is the model's [tool] collision_radius, or the options' when that is absent;
// negative: no tool sphere. Start-up only; the result is a fixed-size value.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>

#include "kinematics/interference_limits.hpp"
#include "kinematics/kin_data.hpp"
#include "kinematics/robot_model.hpp"

namespace arkin::kinematics {

// Where a proxy end point comes from after forward_kinematics(): a segment's child-frame origin, or the
// tool frame origin.
struct ProxyPoint {
  int segment = -1;  // index into KinData::T_world_child; -1 = KinData::T_world_tool
  [[nodiscard]] const Eigen::Vector3d& in_world(const KinData& data) const noexcept {
    return segment < 0 ? data.T_world_tool.t : data.T_world_child[static_cast<std::size_t>(segment)].t;
  }
};

struct LinkProxy {
  int body = -1;  // body index; -1 = the tool sphere
  ProxyPoint a, b;
  double radius = 0.0;  // m
};

struct LinkProxies {
  std::array<LinkProxy, kMaxLinkProxies> proxies{};
  int count = 0;
};

// Axis-aligned bounds of a body's visual geometry in the body frame (m); empty: none.
struct BodyBounds {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  bool empty = true;
  // Grows the box to hold `p`.
  void add(const Eigen::Vector3d& p) {
    min = empty ? p : Eigen::Vector3d(min.cwiseMin(p));
    max = empty ? p : Eigen::Vector3d(max.cwiseMax(p));
    empty = false;
  }
};

struct LinkProxyOptions {
  double default_radius_m = 0.0;            // bodies with neither a collision_radius nor bounds: the bare segment
  double tool_radius_m = -1.0;              // used when the model's [tool] gives no collision_radius; < 0: no sphere
  std::span<const BodyBounds> body_bounds;  // indexed by body; may be shorter or empty
};

LinkProxies make_link_proxies(const RobotModel& model, const LinkProxyOptions& options = {});

// Radius of the smallest capsule about segment [a, b] that contains the box [min, max] (same frame).
double capsule_radius_covering(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const BodyBounds& bounds) noexcept;

}  // namespace arkin::kinematics
