#include "kinematics/link_proxies.hpp"

#include <algorithm>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/shape_distance.hpp"

namespace arkin::kinematics {

double capsule_radius_covering(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const BodyBounds& bounds) noexcept {
  if (bounds.empty) return 0.0;
  // A capsule is convex: holding the box's eight corners, it holds the box.
  double radius = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p((corner & 1) ? bounds.max.x() : bounds.min.x(),
                            (corner & 2) ? bounds.max.y() : bounds.min.y(),
                            (corner & 4) ? bounds.max.z() : bounds.min.z());
    radius = std::max(radius, point_segment_distance(p, a, b));
  }
  return radius;
}

LinkProxies make_link_proxies(const RobotModel& model, const LinkProxyOptions& options) {
  LinkProxies out;
  KinData data;
  (void)forward_kinematics(model, data, model.zero());
  const int body_count = static_cast<int>(model.bodies.size());
  for (int b = 0; b < body_count && out.count < static_cast<int>(kMaxLinkProxies); ++b) {
    const Body& body = model.bodies[static_cast<std::size_t>(b)];
    LinkProxy proxy;
    proxy.body = b;
    proxy.a.segment = body.segment;
    proxy.b.segment = body.segment;
    const Pose3& T_world_body = data.T_world_child[static_cast<std::size_t>(body.segment)];
    double farthest = -1.0;
    for (const Joint& joint : model.joints) {
      if (joint.parent_body != b) continue;
      const int child_segment = model.bodies[static_cast<std::size_t>(joint.child_body)].segment;
      const double length = (data.T_world_child[static_cast<std::size_t>(child_segment)].t - T_world_body.t).norm();
      if (length > farthest) {
        farthest = length;
        proxy.b.segment = child_segment;
      }
    }
    if (farthest < 0.0 && b == model.tool_body) proxy.b.segment = -1;
    if (body.collision_radius >= 0.0) {
      proxy.radius = body.collision_radius;
    } else if (static_cast<std::size_t>(b) < options.body_bounds.size() &&
               !options.body_bounds[static_cast<std::size_t>(b)].empty) {
      // Fit in the body frame at q = 0, where the segment end is where FK puts it.
      const Pose3 T_body_world = T_world_body.inverse();
      proxy.radius =
          capsule_radius_covering(T_body_world * proxy.a.in_world(data), T_body_world * proxy.b.in_world(data),
                                  options.body_bounds[static_cast<std::size_t>(b)]);
    } else {
      proxy.radius = options.default_radius_m;
    }
    out.proxies[static_cast<std::size_t>(out.count++)] = proxy;
  }
  const double tool_radius = model.tool_collision_radius >= 0.0 ? model.tool_collision_radius : options.tool_radius_m;
  if (tool_radius >= 0.0 && out.count < static_cast<int>(kMaxLinkProxies)) {
    LinkProxy tool;
    tool.body = -1;
    tool.a.segment = -1;
    tool.b.segment = -1;
    tool.radius = tool_radius;
    out.proxies[static_cast<std::size_t>(out.count++)] = tool;
  }
  return out;
}

}  // namespace arkin::kinematics
