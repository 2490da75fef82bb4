// Tessellation of the VRML97 geometric primitives (Box, Cylinder, Cone, Sphere) in the shape's own frame
// (metres, Y is the axis of cylinders and cones, centred at the origin as VRML97 specifies).
// Triangles are counter-clockwise seen from outside; normals point outwards. Start-up only.
#pragma once

#include <vector>

#include "render/mesh_set.hpp"

namespace arkin::render {

struct TriangleSoup {
  std::vector<MeshVertex> vertices;
  std::vector<MeshTriangle> triangles;  // local indices
};

void tessellate_box(float size_x, float size_y, float size_z, TriangleSoup& out);
void tessellate_cylinder(float radius, float height, bool bottom, bool side, bool top, int segments, TriangleSoup& out);
void tessellate_cone(float bottom_radius, float height, bool bottom, bool side, int segments, TriangleSoup& out);
void tessellate_sphere(float radius, int segments, int stacks, TriangleSoup& out);

}  // namespace arkin::render
