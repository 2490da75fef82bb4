// The VRML97 corpus in tests/render/data: each file gives the expected meshes or a clear error.
#include "render/vrml_loader.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <string>

namespace {

using arkin::render::load_vrml_file;
using arkin::render::load_vrml_string;
using arkin::render::LoadReport;
using arkin::render::MeshSet;
using arkin::render::MeshSetBuilder;

std::string data(const std::string& name) {
  return std::string(ARKIN_RENDER_TEST_DATA) + "/" + name;
}

struct Loaded {
  LoadReport report;
  MeshSet set;
};

Loaded load(const std::string& name) {
  MeshSetBuilder builder;
  Loaded out;
  out.report = load_vrml_file(data(name), builder);
  out.set = builder.build();
  return out;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The box of instance i: its mesh's bounds through the instance's transform (body frame).
Eigen::AlignedBox3f instance_box(const MeshSet& set, std::size_t i) {
  const auto& inst = set.instances()[i];
  const auto& mesh = set.meshes()[inst.mesh];
  const Eigen::Matrix3f A = Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(inst.linear);
  const Eigen::Vector3f a(inst.translation[0], inst.translation[1], inst.translation[2]);
  Eigen::AlignedBox3f box;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3f p(c & 1 ? mesh.bounds_max[0] : mesh.bounds_min[0],
                            c & 2 ? mesh.bounds_max[1] : mesh.bounds_min[1],
                            c & 4 ? mesh.bounds_max[2] : mesh.bounds_min[2]);
    box.extend(A * p + a);
  }
  return box;
}

TEST(VrmlLoader, EveryPrimitiveTessellatesClosedAndOutward) {
  const Loaded l = load("primitives.wrl");
  ASSERT_TRUE(l.report.ok) << l.report.error;
  ASSERT_EQ(l.set.meshes().size(), 4u);
  EXPECT_EQ(l.set.meshes()[0].triangle_count, 12u);  // box
  // Box material colour reaches the vertices; the others have no Material (white).
  EXPECT_FLOAT_EQ(l.set.vertices()[l.set.meshes()[0].first_vertex].color[0], 1.0f);
  EXPECT_FLOAT_EQ(l.set.vertices()[l.set.meshes()[0].first_vertex].color[1], 0.0f);
  // Box bounds: size 0.2 0.4 0.6 around x = -1.
  EXPECT_NEAR(l.set.meshes()[0].bounds_min[0], -1.1f, 1e-6);
  EXPECT_NEAR(l.set.meshes()[0].bounds_max[2], 0.3f, 1e-6);
  // Every triangle of every closed primitive faces away from the primitive's centre (counter-clockwise).
  const float centres[4] = {-1, 0, 1, 2};
  for (std::size_t m = 0; m < 4; ++m) {
    const auto& mesh = l.set.meshes()[m];
    EXPECT_TRUE(mesh.solid);
    int inward = 0;
    for (std::uint32_t t = mesh.first_triangle; t < mesh.first_triangle + mesh.triangle_count; ++t) {
      const auto& tri = l.set.triangles()[t];
      const float* a = l.set.vertices()[tri.v[0]].position;
      const float* b = l.set.vertices()[tri.v[1]].position;
      const float* c = l.set.vertices()[tri.v[2]].position;
      const float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      const float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
      const float centroid[3] = {(a[0] + b[0] + c[0]) / 3 - centres[m], (a[1] + b[1] + c[1]) / 3,
                                 (a[2] + b[2] + c[2]) / 3};
      if (n[0] * centroid[0] + n[1] * centroid[1] + n[2] * centroid[2] <= 0) {
        ++inward;
      }
    }
    EXPECT_EQ(inward, 0) << "mesh " << m;
  }
}

TEST(VrmlLoader, DefUseSharesNodesAndHeaderSpacingIsTolerated) {
  const Loaded l = load("def_use.wrl");
  ASSERT_TRUE(l.report.ok) << l.report.error;
  // Cube, USE Cube at x=3, USE Link (the cube) at y=3, and a sphere with the reused Red material: the cube is
  // stored once and drawn three times (instances), the sphere once.
  ASSERT_EQ(l.set.meshes().size(), 2u);
  ASSERT_EQ(l.set.instances().size(), 4u);
  EXPECT_EQ(l.set.triangles().size(), 12u + l.set.meshes()[1].triangle_count);
  EXPECT_EQ(l.set.drawn_triangle_count(), 3 * 12u + l.set.meshes()[1].triangle_count);
  EXPECT_EQ(l.set.instances()[1].mesh, 0u);
  EXPECT_EQ(l.set.instances()[2].mesh, 0u);
  EXPECT_FALSE(l.set.instances()[1].override_color);  // the same Material
  EXPECT_NEAR(instance_box(l.set, 1).min().x(), 2.5f, 1e-6);
  EXPECT_NEAR(instance_box(l.set, 2).min().y(), 2.5f, 1e-6);
  const auto& sphere = l.set.meshes()[1];
  EXPECT_FLOAT_EQ(l.set.vertices()[sphere.first_vertex].color[0], 1.0f);
  EXPECT_FLOAT_EQ(l.set.vertices()[sphere.first_vertex].color[2], 0.0f);
}

TEST(VrmlLoader, CommentsAndCommasAreWhitespace) {
  const Loaded l = load("comments_commas.wrl");
  ASSERT_TRUE(l.report.ok) << l.report.error;
  ASSERT_EQ(l.set.meshes().size(), 1u);
  EXPECT_EQ(l.set.meshes()[0].triangle_count, 2u);
  EXPECT_FALSE(l.set.meshes()[0].solid);
  EXPECT_TRUE(l.report.warnings.empty());
}

// Sum of triangle areas (z = 0 plane) of one mesh.
double area_of(const MeshSet& set, std::size_t mesh_index) {
  const auto& mesh = set.meshes()[mesh_index];
  double area = 0;
  for (std::uint32_t t = mesh.first_triangle; t < mesh.first_triangle + mesh.triangle_count; ++t) {
    const auto& tri = set.triangles()[t];
    const float* a = set.vertices()[tri.v[0]].position;
    const float* b = set.vertices()[tri.v[1]].position;
    const float* c = set.vertices()[tri.v[2]].position;
    const double cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    EXPECT_GT(cross, 0.0) << "triangle " << t << " flipped or degenerate";
    area += 0.5 * cross;
  }
  return area;
}

TEST(VrmlLoader, NonConvexFacesAreEarClippedWithoutSpill) {
  const Loaded l = load("nonconvex.wrl");
  ASSERT_TRUE(l.report.ok) << l.report.error;
  ASSERT_EQ(l.set.meshes().size(), 1u);
  EXPECT_EQ(l.set.meshes()[0].triangle_count, 4u + 8u);  // n - 2 per polygon
  // L-shape area 3; star (outer radius 1, inner 0.382): 10 * 0.5 * 1 * 0.382 * sin(36 deg) = 1.1226.
  // A fan from corner 0 would cover area outside the polygons and overlap, so the sum would differ.
  const double expected = 3.0 + 10 * 0.5 * 1.0 * 0.381966 * std::sin(36.0 * 3.14159265358979 / 180.0);
  EXPECT_NEAR(area_of(l.set, 0), expected, 1e-3);
}

TEST(VrmlLoader, IndexedFaceSetColoursNormalsCreaseAndCcw) {
  const Loaded l = load("ifs_attributes.wrl");
  ASSERT_TRUE(l.report.ok) << l.report.error;
  ASSERT_EQ(l.set.meshes().size(), 2u);
  const auto& smooth = l.set.meshes()[0];
  EXPECT_EQ(smooth.triangle_count, 12u);
  EXPECT_NEAR(smooth.transparency, 0.25f, 1e-6);
  EXPECT_NEAR(smooth.emissive[0], 0.1f, 1e-6);
  // creaseAngle 3.0 > 90 deg: the three faces at a corner are averaged, so normals are diagonal; with
  // per-face colours, vertices split by colour only (2 faces of each colour => 8 + ... distinct).
  bool diagonal = false;
  for (std::uint32_t i = smooth.first_vertex; i < smooth.first_vertex + smooth.vertex_count; ++i) {
    const float* n = l.set.vertices()[i].normal;
    if (std::abs(std::abs(n[0]) - std::abs(n[1])) < 1e-3 && std::abs(n[0]) > 0.3f) {
      diagonal = true;
    }
  }
  EXPECT_TRUE(diagonal);
  int red = 0, green = 0, blue = 0;
  for (std::uint32_t i = smooth.first_vertex; i < smooth.first_vertex + smooth.vertex_count; ++i) {
    const float* c = l.set.vertices()[i].color;
    red += c[0] == 1.0f;
    green += c[1] == 1.0f;
    blue += c[2] == 1.0f;
  }
  EXPECT_GT(red, 0);
  EXPECT_GT(green, 0);
  EXPECT_GT(blue, 0);
  // Second cube: ccw FALSE with explicit per-face normals. Stored triangles must be counter-clockwise
  // around the given outward normal.
  const auto& flat = l.set.meshes()[1];
  EXPECT_EQ(flat.triangle_count, 12u);
  for (std::uint32_t t = flat.first_triangle; t < flat.first_triangle + flat.triangle_count; ++t) {
    const auto& tri = l.set.triangles()[t];
    const float* a = l.set.vertices()[tri.v[0]].position;
    const float* b = l.set.vertices()[tri.v[1]].position;
    const float* c = l.set.vertices()[tri.v[2]].position;
    const float* n = l.set.vertices()[tri.v[0]].normal;
    const float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const float g[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    EXPECT_GT(g[0] * n[0] + g[1] * n[1] + g[2] * n[2], 0.0f) << "triangle " << t;
  }
}

TEST(VrmlLoader, TransformAppliesCenterScaleOrientationAndNesting) {
  const Loaded l = load("transform_hierarchy.wrl");
  ASSERT_TRUE(l.report.ok) << l.report.error;
  ASSERT_EQ(l.set.vertices().size(), 3u);
  // Worked by hand from P' = T C R SR S -SR -C P (VRML97 6.52), plus the outer translation.
  const float* p0 = l.set.vertices()[0].position;
  const float* p1 = l.set.vertices()[1].position;
  EXPECT_NEAR(p0[0], 2.0f, 1e-5);
  EXPECT_NEAR(p0[1], 2.0f, 1e-5);
  EXPECT_NEAR(p0[2], 4.0f, 1e-5);
  EXPECT_NEAR(p1[0], 1.5f, 1e-5);
  EXPECT_NEAR(p1[1], 3.5f, 1e-5);
  EXPECT_NEAR(p1[2], 4.0f, 1e-5);
}

TEST(VrmlLoader, InlineResolvesRelativeUrlsTryingEachInTurn) {
  const Loaded l = load("inline_parent.wrl");
  ASSERT_TRUE(l.report.ok) << l.report.error;
  ASSERT_EQ(l.set.meshes().size(), 1u);
  EXPECT_NEAR(l.set.meshes()[0].bounds_min[2], 4.5f, 1e-6);  // the parent's Transform applies
}

TEST(VrmlLoader, UnknownNodesAreSkippedWithOneWarningEach) {
  const Loaded l = load("unknown_nodes.wrl");
  ASSERT_TRUE(l.report.ok) << l.report.error;
  // The top-level Box, the chosen Switch child (a Box) and the Anchor's Sphere.
  ASSERT_EQ(l.set.meshes().size(), 3u);
  for (const char* type : {"WorldInfo", "Viewpoint", "Script"}) {
    bool found = false;
    for (const std::string& w : l.report.warnings) {
      found = found || contains(w, std::string("node ") + type + " ");
    }
    EXPECT_TRUE(found) << type;
  }
  EXPECT_EQ(l.report.warnings.size(), 3u);  // the PROTO and EXTERNPROTO are declared, never used
  EXPECT_TRUE(contains(l.report.warnings.front(), "unknown_nodes.wrl:4:1: skipped unsupported node WorldInfo"))
      << l.report.warnings.front();
}

TEST(VrmlLoader, GroupingNodesDrawTheirChosenChildren) {
  const Loaded l = load("grouping_nodes.wrl");
  ASSERT_TRUE(l.report.ok) << l.report.error;
  // Switch child 1, Collision children (not the proxy), LOD levels 0 and 1 (chosen per frame; level 1 is the
  // large box), Anchor and Billboard children.
  ASSERT_EQ(l.set.meshes().size(), 6u);
  ASSERT_EQ(l.set.lods().size(), 1u);
  EXPECT_EQ(l.set.instances()[2].lod, 0u);
  EXPECT_EQ(l.set.instances()[2].lod_level, 0u);
  EXPECT_EQ(l.set.instances()[3].lod, 0u);
  EXPECT_EQ(l.set.instances()[3].lod_level, 1u);
  EXPECT_EQ(l.set.instances()[4].lod, arkin::render::kNoLod);
  for (std::size_t i = 0; i < 5; ++i) {
    const auto& m = l.set.meshes()[i < 3 ? i : i + 1];
    const float half = 0.05f * static_cast<float>(i + 1);
    EXPECT_NEAR(m.bounds_min[0], static_cast<float>(i + 1) - half, 1e-5) << i;
    EXPECT_NEAR(m.bounds_max[0], static_cast<float>(i + 1) + half, 1e-5) << i;
  }
  int text_warnings = 0;
  for (const std::string& w : l.report.warnings) {
    text_warnings += contains(w, "node Text ");
  }
  EXPECT_EQ(text_warnings, 1);  // two Text nodes, one warning
  EXPECT_EQ(l.report.warnings.size(), 1u);
}

TEST(VrmlLoader, ProtoInstancesExpandWithBindingsDefaultsAndNesting) {
  const Loaded l = load("proto_nested.wrl");
  ASSERT_TRUE(l.report.ok) << l.report.error;
  // J1's box, the second Joint's box, and USE J1 inside it (an instance of J1's box).
  ASSERT_EQ(l.set.meshes().size(), 2u);
  ASSERT_EQ(l.set.instances().size(), 3u);
  const auto& m = l.set.meshes();
  EXPECT_NEAR(m[0].bounds_min[0], 0.5f, 1e-6);  // default size 1, the instance's translation
  EXPECT_NEAR(m[0].bounds_max[0], 1.5f, 1e-6);
  EXPECT_NEAR(m[1].bounds_min[1], 1.0f, 1e-6);  // size 2 given, at y = 2
  EXPECT_NEAR(m[1].bounds_max[1], 3.0f, 1e-6);
  EXPECT_EQ(l.set.instances()[2].mesh, 0u);
  EXPECT_NEAR(instance_box(l.set, 2).min().x(), 0.5f, 1e-6);  // USE J1 under the second Joint: x 1, y 2
  EXPECT_NEAR(instance_box(l.set, 2).min().y(), 1.5f, 1e-6);
  const auto v0 = l.set.vertices()[m[0].first_vertex];
  const auto v1 = l.set.vertices()[m[1].first_vertex];
  EXPECT_FLOAT_EQ(v0.color[0], 1.0f);  // default colour red
  EXPECT_FLOAT_EQ(v0.color[1], 0.0f);
  EXPECT_FLOAT_EQ(v1.color[0], 0.0f);  // the instance's green
  EXPECT_FLOAT_EQ(v1.color[1], 1.0f);
  for (const std::string& w : l.report.warnings) {
    EXPECT_TRUE(contains(w, "node Script ")) << w;  // the Joint body's Script only
  }
}

TEST(VrmlLoader, ExternProtoResolvesFromTheFirstUrlThatReads) {
  const Loaded l = load("externproto.wrl");
  ASSERT_TRUE(l.report.ok) << l.report.error;
  ASSERT_EQ(l.set.meshes().size(), 2u);
  EXPECT_NEAR(l.set.meshes()[0].bounds_max[2], 1.5f, 1e-6);   // size 3 3 3
  EXPECT_NEAR(l.set.meshes()[1].bounds_max[2], 0.05f, 1e-6);  // the library's default 1 1 0.1
  EXPECT_NEAR(l.set.meshes()[1].bounds_min[0], 4.5f, 1e-6);
  MeshSetBuilder builder;
  const LoadReport missing = load_vrml_string("#VRML V2.0 utf8\nEXTERNPROTO P [ ] \"nowhere.wrl#P\"\nP { }", "x.wrl",
                                              ARKIN_RENDER_TEST_DATA, builder);
  EXPECT_FALSE(missing.ok);
  EXPECT_TRUE(contains(missing.error, "x.wrl:3:1: EXTERNPROTO P: no url found ('nowhere.wrl#P'")) << missing.error;
  const LoadReport no_such = load_vrml_string("#VRML V2.0 utf8\nEXTERNPROTO Q [ ] \"proto_library.wrl#Q\"\nQ { }",
                                              "x.wrl", ARKIN_RENDER_TEST_DATA, builder);
  EXPECT_TRUE(contains(no_such.error, "proto_library.wrl has no PROTO Q")) << no_such.error;
  const LoadReport refused =
      load_vrml_string("#VRML V2.0 utf8\nEXTERNPROTO P [ ] \"a.wrl\"\nP { }", "x.wrl", "", builder);
  EXPECT_TRUE(contains(refused.error, "not allowed here")) << refused.error;
}

TEST(VrmlLoader, ProtoErrorsAreClearAndExpansionIsBounded) {
  MeshSetBuilder builder;
  const LoadReport field = load_vrml_string(
      "#VRML V2.0 utf8\nPROTO P [ field SFFloat r 1 ] { Shape { geometry Sphere { radius IS r } } }\nP { bogus 1 }",
      "x.wrl", "", builder);
  EXPECT_TRUE(contains(field.error, "x.wrl:3:5: PROTO P has no field 'bogus'")) << field.error;
  const LoadReport is = load_vrml_string("#VRML V2.0 utf8\nPROTO P [ ] {\n  Transform { translation IS t } }\nP { }",
                                         "x.wrl", "", builder);
  EXPECT_TRUE(contains(is.error, "x.wrl:3:30: IS t: PROTO P has no such field (in PROTO P used at x.wrl:4:1)"))
      << is.error;
  const LoadReport outside = load_vrml_string("#VRML V2.0 utf8\nTransform { translation IS t }", "x.wrl", "", builder);
  EXPECT_TRUE(contains(outside.error, "IS outside a PROTO body")) << outside.error;
  // Ten instances of the previous PROTO per level: 10^6 boxes if expanded; the instance cap ends it.
  std::string bomb = "#VRML V2.0 utf8\nPROTO P0 [ ] { Shape { geometry Box { } } }\n";
  for (int i = 1; i <= 6; ++i) {
    bomb += "PROTO P" + std::to_string(i) + " [ ] { Group { children [";
    for (int k = 0; k < 10; ++k) {
      bomb += " P" + std::to_string(i - 1) + " { }";
    }
    bomb += " ] } }\n";
  }
  bomb += "P6 { }\n";
  const LoadReport exploded = load_vrml_string(bomb, "bomb.wrl", "", builder);
  EXPECT_FALSE(exploded.ok);
  EXPECT_TRUE(contains(exploded.error,
                       "more than " + std::to_string(arkin::render::limits::kMaxProtoInstances) + " PROTO instances"))
      << exploded.error;
  // A PROTO cannot use itself: inside its own body its name is unknown (skipped with a warning).
  MeshSetBuilder b2;
  const LoadReport self = load_vrml_string(
      "#VRML V2.0 utf8\nPROTO A [ ] { Group { children [ A { } Shape { geometry Box { } } ] } }\nA { }", "x.wrl", "",
      b2);
  ASSERT_TRUE(self.ok) << self.error;
  EXPECT_EQ(b2.mesh_count(), 1u);
  ASSERT_EQ(self.warnings.size(), 1u);
  EXPECT_TRUE(contains(self.warnings[0], "x.wrl:2:34: skipped unsupported node A")) << self.warnings[0];
}

TEST(VrmlLoader, Vrml1IsRefusedWithPosition) {
  const Loaded l = load("vrml1.wrl");
  EXPECT_FALSE(l.report.ok);
  EXPECT_TRUE(contains(l.report.error, "vrml1.wrl:1:7: VRML 1.0 is not supported")) << l.report.error;
}

TEST(VrmlLoader, TruncatedFileNamesWhereAndWhatWasOpen) {
  const Loaded l = load("truncated.wrl");
  EXPECT_FALSE(l.report.ok);
  EXPECT_TRUE(contains(l.report.error, "truncated.wrl:8:1: unexpected end of file")) << l.report.error;
  EXPECT_TRUE(contains(l.report.error, "opened at 7:34")) << l.report.error;
}

TEST(VrmlLoader, AbsurdNumbersAndBadIndicesAreErrors) {
  const Loaded absurd = load("absurd_number.wrl");
  EXPECT_FALSE(absurd.report.ok);
  EXPECT_TRUE(contains(absurd.report.error, "absurd_number.wrl:3:19: number out of range: 1e400"))
      << absurd.report.error;
  const Loaded index = load("bad_index.wrl");
  EXPECT_FALSE(index.report.ok);
  EXPECT_TRUE(contains(index.report.error, "bad_index.wrl:3:3: coordIndex 7 out of range (3 points)"))
      << index.report.error;
  MeshSetBuilder builder;
  const LoadReport huge = load_vrml_string(
      "#VRML V2.0 utf8\nTransform { scale 1e12 1e12 1e12 children "
      "Transform { scale 1e12 1 1 children Shape { geometry Box {} } } }",
      "huge.wrl", "", builder);
  EXPECT_FALSE(huge.ok);
  EXPECT_TRUE(contains(huge.error, "vertex out of range")) << huge.error;
}

// Nesting is counted in nodes, not brackets: CAD exports of arms nest 45 Transforms (90 brackets); 300 load.
TEST(VrmlLoader, NestingIsCountedInNodesWithAFixedCap) {
  auto nested = [](int depth) {
    std::string text = "#VRML V2.0 utf8\n";
    for (int i = 0; i < depth; ++i) {
      text += "Transform { translation 0 0 0.001 children [\n";
    }
    text += "Shape { geometry Box {} }\n";
    for (int i = 0; i < depth; ++i) {
      text += "] }\n";
    }
    return text;
  };
  MeshSetBuilder builder;
  const LoadReport deep = load_vrml_string(nested(300), "deep.wrl", "", builder);
  ASSERT_TRUE(deep.ok) << deep.error;
  const MeshSet set = builder.build();
  ASSERT_EQ(set.meshes().size(), 1u);
  EXPECT_NEAR(set.meshes()[0].bounds_min[2], 0.3f - 1.0f, 1e-4);  // every Transform applied
  MeshSetBuilder b2;
  const LoadReport too_deep =
      load_vrml_string(nested(arkin::render::limits::kMaxVrmlNesting + 5), "too_deep.wrl", "", b2);
  EXPECT_FALSE(too_deep.ok);
  EXPECT_TRUE(contains(too_deep.error, "too_deep.wrl:") &&
              contains(too_deep.error,
                       "nesting deeper than " + std::to_string(arkin::render::limits::kMaxVrmlNesting) + " nodes"))
      << too_deep.error;
  // A skipped (unknown) node's brackets still count: deep junk is refused, not recursed into.
  std::string junk = "#VRML V2.0 utf8\nWorldInfo { info [\n";
  for (int i = 0; i < arkin::render::limits::kMaxVrmlNesting + 5; ++i) {
    junk += "[";
  }
  MeshSetBuilder b3;
  const LoadReport skipped = load_vrml_string(junk, "junk.wrl", "", b3);
  EXPECT_FALSE(skipped.ok);
  EXPECT_TRUE(contains(skipped.error, "nesting deeper than")) << skipped.error;
}

TEST(VrmlLoader, HeaderIsLenientAndInlinedPartsMayOmitIt) {
  // "# VRML V2.0 utf8" after a UTF-8 byte order mark; it Inlines a part without any header.
  const Loaded l = load("bom_space_header.wrl");
  ASSERT_TRUE(l.report.ok) << l.report.error;
  ASSERT_EQ(l.set.meshes().size(), 1u);
  EXPECT_NEAR(l.set.meshes()[0].bounds_min[0], 0.5f, 1e-6);
  // The same part loaded on its own is refused: only Inlined parts may omit the header.
  const Loaded part = load("headerless_part.wrl");
  EXPECT_FALSE(part.report.ok);
  EXPECT_TRUE(contains(part.report.error, "headerless_part.wrl:1:1: missing header")) << part.report.error;
  MeshSetBuilder builder;
  EXPECT_TRUE(load_vrml_string("  #  VRML V2.0 utf8\nShape { geometry Box {} }", "x.wrl", "", builder).ok);
  EXPECT_FALSE(load_vrml_string("# VRML V1.0 ascii\n", "x.wrl", "", builder).ok);
}

TEST(VrmlLoader, NotANumberAndControlCharactersAreNamed) {
  MeshSetBuilder builder;
  const LoadReport nan = load_vrml_string("#VRML V2.0 utf8\nTransform { translation 0 NaN 0 }", "x.wrl", "", builder);
  EXPECT_FALSE(nan.ok);
  EXPECT_TRUE(contains(nan.error, "x.wrl:2:27: Transform.translation: not a number: 'NaN'")) << nan.error;
  const LoadReport inf = load_vrml_string("#VRML V2.0 utf8\nTransform { scale [ 1 inf 1 ] }", "x.wrl", "", builder);
  EXPECT_TRUE(contains(inf.error, "Transform.scale: not a number: 'inf'")) << inf.error;
  const LoadReport minus_nan = load_vrml_string("#VRML V2.0 utf8\nTransform { scale 1 -nan 1 }", "x.wrl", "", builder);
  EXPECT_TRUE(contains(minus_nan.error, "not a number: -nan")) << minus_nan.error;
  const std::string with_nul = std::string("#VRML V2.0 utf8\nShape {") + '\0' + "}";
  const LoadReport nul = load_vrml_string(with_nul, "x.wrl", "", builder);
  EXPECT_FALSE(nul.ok);
  EXPECT_TRUE(contains(nul.error, "x.wrl:2:8: unexpected control character \\0")) << nul.error;
  EXPECT_EQ(nul.error.find('\0'), std::string::npos);
  const LoadReport bell = load_vrml_string("#VRML V2.0 utf8\nShape\x07 {}", "x.wrl", "", builder);
  EXPECT_TRUE(contains(bell.error, "\\x07")) << bell.error;
}

TEST(VrmlLoader, DefUseExpansionAndCapacityAreBounded) {
  // Each level uses the previous one twice: 2^40 boxes if expanded naively.
  std::string text = "#VRML V2.0 utf8\nDEF L0 Shape { geometry Box {} }\n";
  for (int i = 1; i <= 40; ++i) {
    text += "DEF L" + std::to_string(i) + " Group { children [ USE L" + std::to_string(i - 1) + " USE L" +
            std::to_string(i - 1) + " ] }\n";
  }
  MeshSetBuilder builder;
  const LoadReport r = load_vrml_string(text, "bomb.wrl", "", builder);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.error, "model too large")) << r.error;
  // The message states the need and the capacity.
  arkin::render::MeshCapacity small;
  small.max_triangles = 20;
  MeshSetBuilder tiny(small);
  const LoadReport t = load_vrml_string("#VRML V2.0 utf8\nShape { geometry Box {} }\nShape { geometry Box {} }",
                                        "two_boxes.wrl", "", tiny);
  EXPECT_FALSE(t.ok);
  EXPECT_TRUE(contains(t.error, "model too large: 24 triangles, capacity 20")) << t.error;
}

// A USEd part is stored once: 200 uses of a 10,000-triangle part store 10,000 triangles and draw 2,000,000.
TEST(VrmlLoader, UseSharesStoredGeometry) {
  std::string text =
      "#VRML V2.0 utf8\nDEF Part Transform { children Shape { geometry IndexedFaceSet { coord "
      "Coordinate { point [\n";
  constexpr int kN = 100;  // (kN x kN/2) quads, two triangles each: 10,000 triangles
  for (int j = 0; j <= kN / 2; ++j) {
    for (int i = 0; i <= kN; ++i) {
      text += std::to_string(0.001 * i) + " " + std::to_string(0.001 * j) + " 0,\n";
    }
  }
  text += "] } coordIndex [\n";
  for (int j = 0; j < kN / 2; ++j) {
    for (int i = 0; i < kN; ++i) {
      const int a = j * (kN + 1) + i;
      text += std::to_string(a) + " " + std::to_string(a + 1) + " " + std::to_string(a + kN + 2) + " " +
              std::to_string(a + kN + 1) + " -1\n";
    }
  }
  text += "] } } }\n";
  for (int k = 1; k < 200; ++k) {
    text += "Transform { translation " + std::to_string(0.2 * (k % 20)) + " " + std::to_string(0.1 * (k / 20)) +
            " 0 rotation 0 0 1 " + std::to_string(0.01 * k) + " children USE Part }\n";
  }
  MeshSetBuilder builder;
  const LoadReport r = load_vrml_string(text, "part_200.wrl", "", builder);
  ASSERT_TRUE(r.ok) << r.error;
  const MeshSet set = builder.build();
  EXPECT_EQ(set.triangles().size(), 10000u);
  EXPECT_EQ(set.drawn_triangle_count(), 2000000u);
  EXPECT_EQ(set.meshes().size(), 1u);
  EXPECT_EQ(set.instances().size(), 200u);
  EXPECT_TRUE(set.instances()[0].identity);
  EXPECT_FALSE(set.instances()[7].identity);
  EXPECT_TRUE(set.instances()[7].rigid);
  EXPECT_LT(set.memory_bytes(), 500000u);  // copies: 2e6 x 12 bytes of triangles alone
  std::printf("200 uses of a 10k-triangle part: %zu stored, %zu drawn, store %.2f MB\n", set.triangles().size(),
              set.drawn_triangle_count(), static_cast<double>(set.memory_bytes()) / 1e6);

  // The instance records are capped with a clear message.
  arkin::render::MeshCapacity few;
  few.max_instances = 5;
  MeshSetBuilder capped(few);
  const LoadReport c = load_vrml_string(text, "part_200.wrl", "", capped);
  EXPECT_FALSE(c.ok);
  EXPECT_TRUE(contains(c.error, "model too large: 6 instances, capacity 5")) << c.error;
  few.max_instances = 1000;
  few.max_drawn_triangles = 1000000;
  MeshSetBuilder drawn_capped(few);
  const LoadReport d = load_vrml_string(text, "part_200.wrl", "", drawn_capped);
  EXPECT_FALSE(d.ok);
  EXPECT_TRUE(contains(d.error, "model too large: 1010000 triangles drawn (instances counted), capacity 1000000"))
      << d.error;
}

// The corpus' heavy-USE assembly: nested DEF/USE, a mirrored stretched use and a use under another Material.
TEST(VrmlLoader, HeavyUseCorpusFileIsInstanced) {
  const Loaded l = load("cad_corpus/heavy_use.wrl");
  ASSERT_TRUE(l.report.ok) << l.report.error;
  ASSERT_EQ(l.set.meshes().size(), 1u);
  EXPECT_EQ(l.set.triangles().size(), 796u);
  EXPECT_EQ(l.set.instances().size(), 202u);
  EXPECT_EQ(l.set.drawn_triangle_count(), 202u * 796u);
  const auto& mirrored = l.set.instances()[200];
  EXPECT_TRUE(mirrored.mirrored);
  EXPECT_FALSE(mirrored.rigid);
  const auto& red = l.set.instances()[201];
  EXPECT_TRUE(red.override_color);
  EXPECT_FLOAT_EQ(red.color[0], 0.9f);
  EXPECT_NEAR(instance_box(l.set, 200).max().x(), -0.1f + 0.02f, 1e-6);  // x mirrored about -0.1
  EXPECT_NEAR(instance_box(l.set, 200).max().y(), 0.04f, 1e-6);          // y doubled
}

// When the mesh records are all used, shapes drawn alike join the last record; a new look is still an error.
TEST(VrmlLoader, ShapesBeyondTheMeshRecordsJoinTheLastWhenDrawnAlike) {
  arkin::render::MeshCapacity two;
  two.max_meshes = 2;
  std::string text = "#VRML V2.0 utf8\nShape { geometry Box { } }\n";
  for (int i = 1; i < 6; ++i) {  // separate Boxes (a USE would be an instance, not a record)
    text += "Transform { translation " + std::to_string(3 * i) + " 0 0 children Shape { geometry Box { } } }\n";
  }
  MeshSetBuilder builder(two);
  const LoadReport r = load_vrml_string(text, "six.wrl", "", builder);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(builder.merged_mesh_count(), 4u);
  const MeshSet set = builder.build();
  ASSERT_EQ(set.meshes().size(), 2u);
  EXPECT_EQ(set.triangles().size(), 6u * 12u);
  EXPECT_EQ(set.meshes()[1].triangle_count, 5u * 12u);
  EXPECT_EQ(set.meshes()[1].first_triangle + set.meshes()[1].triangle_count, set.triangles().size());
  EXPECT_NEAR(set.meshes()[1].bounds_max[0], 16.0f, 1e-5);  // grown to the last box
  for (const auto& t : set.triangles()) {
    for (const std::uint32_t v : t.v) {
      ASSERT_LT(v, set.vertices().size());
    }
  }
  EXPECT_EQ(set.memory_bytes() >= set.vertices().size() * sizeof(arkin::render::MeshVertex) +
                                      set.triangles().size() * sizeof(arkin::render::MeshTriangle),
            true);
  MeshSetBuilder b2(two);
  const LoadReport other = load_vrml_string(
      "#VRML V2.0 utf8\nShape { geometry Box { } }\nShape { geometry Box { } }\nShape { geometry IndexedFaceSet { "
      "solid FALSE coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 ] } }",
      "three.wrl", "", b2);
  EXPECT_FALSE(other.ok);
  EXPECT_TRUE(contains(other.error, "model too large: 3 shapes, capacity 2")) << other.error;
}

TEST(VrmlLoader, ScaleConvertsFileUnitsBeforeThePlacement) {
  MeshSetBuilder builder;
  arkin::Pose3 T = arkin::Pose3::identity();
  T.t = Eigen::Vector3d(1, 0, 0);
  const LoadReport r = load_vrml_file(data("cad_corpus/mm_bracket.wrl"), builder, 0, T, 0.001);
  ASSERT_TRUE(r.ok) << r.error;
  const MeshSet set = builder.build();
  ASSERT_EQ(set.meshes().size(), 2u);
  EXPECT_NEAR(set.meshes()[0].bounds_min[0], 1.0f, 1e-6);   // 0 mm, then the placement
  EXPECT_NEAR(set.meshes()[0].bounds_max[0], 1.12f, 1e-6);  // 120 mm
  EXPECT_NEAR(set.meshes()[1].bounds_max[2], 0.066f, 1e-6);
  MeshSetBuilder b2;
  const LoadReport bad = load_vrml_string("#VRML V2.0 utf8\n", "x.wrl", "", b2, 0, arkin::Pose3::identity(), -1.0);
  EXPECT_FALSE(bad.ok);
  EXPECT_TRUE(contains(bad.error, "x.wrl: scale must be a positive finite number")) << bad.error;
}

TEST(VrmlLoader, ExtrusionIsSweptClosedAndOutward) {
  MeshSetBuilder builder;
  const LoadReport r =
      load_vrml_string("#VRML V2.0 utf8\nShape { geometry Extrusion { } }", "extrusion.wrl", "", builder);
  ASSERT_TRUE(r.ok) << r.error;
  const MeshSet set = builder.build();
  ASSERT_EQ(set.triangles().size(), 12u);  // the default: a 2 x 1 x 2 box, 4 sides and 2 caps
  const auto& m = set.meshes()[0];
  EXPECT_FLOAT_EQ(m.bounds_min[1], 0.0f);
  EXPECT_FLOAT_EQ(m.bounds_max[1], 1.0f);
  EXPECT_FLOAT_EQ(m.bounds_min[0], -1.0f);
  EXPECT_FLOAT_EQ(m.bounds_max[2], 1.0f);
  const Eigen::Vector3f centre(0, 0.5f, 0);
  for (const auto& t : set.triangles()) {
    const auto P = [&](int k) {
      const auto& p = set.vertices()[t.v[k]].position;
      return Eigen::Vector3f(p[0], p[1], p[2]);
    };
    const Eigen::Vector3f n = (P(1) - P(0)).cross(P(2) - P(0));
    EXPECT_GT(n.dot((P(0) + P(1) + P(2)) / 3 - centre), 0.0f);  // counter-clockwise seen from outside
  }
  MeshSetBuilder b2;
  const LoadReport bad =
      load_vrml_string("#VRML V2.0 utf8\nShape { geometry Extrusion { scale [ 1 ] } }", "extrusion.wrl", "", b2);
  EXPECT_FALSE(bad.ok);
  EXPECT_TRUE(contains(bad.error, "Extrusion.scale: 1 numbers, expected a non-empty multiple of 2")) << bad.error;
}

// The OpenHRP-style PA10-like arm of the CAD corpus: the Joint tree, fields, Segment inertia and per-joint
// geometry on one body per joint.
TEST(VrmlRobot, OpenHrpJointsSegmentsAndGeometryPerJoint) {
  MeshSetBuilder builder;
  const arkin::render::VrmlRobot robot = arkin::render::load_vrml_robot(data("cad_corpus/openhrp_pa10.wrl"), &builder);
  ASSERT_TRUE(robot.report.ok) << robot.report.error;
  ASSERT_EQ(robot.joints.size(), 8u);  // the fixed base and J1..J7
  EXPECT_EQ(robot.joints[0].name, "BASE");
  EXPECT_EQ(robot.joints[0].type, "fixed");
  EXPECT_EQ(robot.joints[0].parent, -1);
  EXPECT_EQ(robot.joints[0].triangles, 12u);  // the base Box
  EXPECT_DOUBLE_EQ(robot.joints[0].mass, 10.0);
  EXPECT_NEAR(robot.joints[0].center_of_mass.z(), 0.05, 1e-12);
  EXPECT_NEAR(robot.joints[0].moments_of_inertia(2, 2), 0.04, 1e-12);
  const double offsets[7] = {0.117, 0.2, 0.2, 0.25, 0.24, 0.24, 0.08};
  for (int k = 1; k <= 7; ++k) {
    const auto& j = robot.joints[static_cast<std::size_t>(k)];
    SCOPED_TRACE(j.name);
    EXPECT_EQ(j.name, "J" + std::to_string(k));
    EXPECT_EQ(j.type, "rotate");
    EXPECT_EQ(j.id, k - 1);
    EXPECT_EQ(j.parent, k - 1);
    EXPECT_NEAR(j.T_parent_joint.t.z(), offsets[k - 1], 1e-12);
    EXPECT_NEAR(j.axis.y(), k % 2 == 0 ? 1.0 : 0.0, 1e-12);  // J2, J4, J6 pitch about y
    ASSERT_EQ(j.ulimit.size(), 1u);
    EXPECT_NEAR(j.ulimit[0], -j.llimit[0], 1e-12);
    EXPECT_EQ(j.segments, 1);
    EXPECT_NEAR(j.mass, 3.0 - 0.3 * (k - 1), 1e-9);
    EXPECT_EQ(j.triangles, 28u);  // an octagonal prism: 2 x 6 cap triangles + 8 x 2 side triangles
  }
  EXPECT_NEAR(robot.joints[1].ulimit[0], 3.14, 1e-12);
  const MeshSet set = builder.build();
  EXPECT_EQ(set.body_count(), 8);
  EXPECT_EQ(set.triangles().size(), 12u + 7u * 28u);
  // Geometry is in the joint frame: J3's prism starts at its joint (z 0), not at the arm's height.
  for (const auto& m : set.meshes()) {
    if (m.body == 3) {
      EXPECT_NEAR(m.bounds_min[2], 0.0f, 1e-6);
      EXPECT_NEAR(m.bounds_max[2], 0.25f, 1e-6);
    }
  }
  // The same text read from memory (what the fuzz target does) gives the same joints.
  std::string text;
  {
    std::FILE* f = std::fopen(data("cad_corpus/openhrp_pa10.wrl").c_str(), "rb");
    ASSERT_NE(f, nullptr);
    char chunk[4096];
    for (std::size_t n; (n = std::fread(chunk, 1, sizeof chunk, f)) > 0;) text.append(chunk, n);
    std::fclose(f);
  }
  const arkin::render::VrmlRobot again = arkin::render::load_vrml_robot_string(text, "pa10.wrl", "");
  ASSERT_TRUE(again.report.ok) << again.report.error;
  ASSERT_EQ(again.joints.size(), robot.joints.size());
  EXPECT_EQ(again.joints[7].name, "J7");
  EXPECT_EQ(again.joints[3].triangles, 0u);  // no builder given: the description only
  // A file without Joints is not a robot.
  const arkin::render::VrmlRobot none = arkin::render::load_vrml_robot(data("primitives.wrl"));
  EXPECT_FALSE(none.report.ok);
  EXPECT_TRUE(contains(none.report.error, "no Joint")) << none.report.error;
}

TEST(VrmlLoader, SyntaxErrorsAreClear) {
  MeshSetBuilder builder;
  const LoadReport missing_header = load_vrml_string("Shape {}", "x.wrl", "", builder);
  EXPECT_TRUE(contains(missing_header.error, "x.wrl:1:1: missing header")) << missing_header.error;
  const LoadReport use = load_vrml_string("#VRML V2.0 utf8\nUSE Nothing", "x.wrl", "", builder);
  EXPECT_TRUE(contains(use.error, "x.wrl:2:5: USE of undefined name 'Nothing'")) << use.error;
  const LoadReport field = load_vrml_string("#VRML V2.0 utf8\nTransform { translation 1 2 }", "x.wrl", "", builder);
  EXPECT_TRUE(contains(field.error, "x.wrl:2:13: Transform.translation: expected 3 numbers, got 2")) << field.error;
  const LoadReport inline_refused = load_vrml_string("#VRML V2.0 utf8\nInline { url \"a.wrl\" }", "x.wrl", "", builder);
  EXPECT_FALSE(inline_refused.ok);
}

}  // namespace
