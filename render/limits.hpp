// Fixed capacities of the renderer. The mesh caps come from base/limits.hpp; the rest is local.
#pragma once

#include <cstddef>

#include "base/limits.hpp"

namespace arkin::render::limits {

// Whole mesh set (all bodies, all shapes), enforced at load: "model too large: N triangles, capacity M".
inline constexpr std::size_t kMaxVertices = arkin::limits::kMaxMeshVertices;
inline constexpr std::size_t kMaxTriangles = arkin::limits::kMaxMeshTriangles;
inline constexpr std::size_t kMaxMeshes = 1024;  // shapes
// Instances: a stored mesh drawn again with its own transform and colour (a VRML USE of a geometry it already
// stored). Every mesh's first use is an instance too. The triangles drawn (every instance's mesh counted) are
// capped apart from the stored ones: that cap bounds the work of a frame.
inline constexpr std::size_t kMaxInstances = 16384;
inline constexpr std::size_t kMaxDrawnTriangles = 4 * kMaxTriangles;
// VRML LOD nodes with more than one level (each is chosen per frame by the camera's distance) and the levels one
// may have (ranges + 1).
inline constexpr std::size_t kMaxLods = 1024;
inline constexpr std::size_t kMaxLodLevels = 16;
// VRML IndexedLineSet segments and PointSet points, drawn 1 px wide, unlit.
inline constexpr std::size_t kMaxLineSegments = 262144;
inline constexpr std::size_t kMaxPoints = 262144;
// RasterTarget's screen vertices when the caller does not size it to its model (it should: the arkin
// commands and the frame pipeline pass the model's vertex count). The whole-robot cap above is far larger.
inline constexpr std::size_t kDefaultRasterVertices = 131072;
inline constexpr std::size_t kMaxBodies = arkin::limits::kMaxBodies;

// VRML parsing (start-up): nesting of nodes (a `Transform { children [ ... ] }` is one level; CAD exports of
// robot arms nest 45 Transforms, so 512 leaves room), Inline recursion, polygon size.
inline constexpr int kMaxVrmlNesting = 512;
inline constexpr int kMaxInlineDepth = 8;
inline constexpr std::size_t kMaxPolygonVertices = 4096;
// PROTO expansion: instances in one file (with its Inlines' own budgets), instances nested in instances,
// interface fields, and tokens lexed in PROTO bodies plus values copied through IS (bounds a PROTO that
// multiplies its instances). EXTERNPROTO files nest at most kMaxInlineDepth deep.
inline constexpr std::size_t kMaxProtoInstances = 100000;
inline constexpr int kMaxProtoDepth = 64;
inline constexpr std::size_t kMaxProtoFields = 256;
inline constexpr std::size_t kMaxProtoExpansionTokens = 20000000;

// Primitive tessellation (segments around the axis, sphere stacks).
inline constexpr int kPrimitiveSegments = 24;
inline constexpr int kSphereStacks = 12;

// Frame size the raster workspace may be built for.
inline constexpr int kMaxFrameWidth = arkin::limits::kMaxFrameWidth;
inline constexpr int kMaxFrameHeight = arkin::limits::kMaxFrameHeight;

// A triangle clipped by the near plane and the four guard-band planes has at most 3 + 5 vertices.
inline constexpr int kMaxClippedVertices = 8;

}  // namespace arkin::render::limits
