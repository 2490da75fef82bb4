// Coin3D (Debian libcoin-dev) as an independent VRML97 reader: for every file of the CAD/robot-tool corpus
// (tests/render/data/cad_corpus, written by make_corpus.py) and a generated big mesh, the loader's triangle
// count and bounding box must agree with Coin's (SoDB::readAll + SoCallbackAction triangle callback, the
// triangles' corners through the model matrix). Host only.
#include <Inventor/SbMatrix.h>
#include <Inventor/SoDB.h>
#include <Inventor/SoInput.h>
#include <Inventor/SoPrimitiveVertex.h>
#include <Inventor/actions/SoCallbackAction.h>
#include <Inventor/nodes/SoSeparator.h>
#include <Inventor/nodes/SoShape.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "render/vrml_loader.hpp"

namespace {

namespace fs = std::filesystem;
using arkin::render::MeshSet;
using arkin::render::MeshSetBuilder;

struct Stats {
  bool ok = false;
  std::string error;
  std::size_t triangles = 0;
  double min[3] = {1e300, 1e300, 1e300};
  double max[3] = {-1e300, -1e300, -1e300};
  void add(const double p[3]) {
    for (int a = 0; a < 3; ++a) {
      min[a] = std::min(min[a], p[a]);
      max[a] = std::max(max[a], p[a]);
    }
  }
};

void coin_triangle(void* data, SoCallbackAction* action, const SoPrimitiveVertex* v1, const SoPrimitiveVertex* v2,
                   const SoPrimitiveVertex* v3) {
  auto* stats = static_cast<Stats*>(data);
  ++stats->triangles;
  const SbMatrix& model = action->getModelMatrix();
  for (const SoPrimitiveVertex* v : {v1, v2, v3}) {
    SbVec3f p;
    model.multVecMatrix(v->getPoint(), p);
    const double q[3] = {p[0], p[1], p[2]};
    stats->add(q);
  }
}

Stats read_with_coin(const std::string& path) {
  static const bool initialised = [] {
    SoDB::init();
    return true;
  }();
  (void)initialised;
  Stats stats;
  SoInput in;
  if (!in.openFile(path.c_str())) {
    stats.error = "Coin cannot open " + path;
    return stats;
  }
  SoSeparator* root = SoDB::readAll(&in);
  if (root == nullptr) {
    stats.error = "Coin cannot read " + path;
    return stats;
  }
  root->ref();
  SoCallbackAction action;
  action.addTriangleCallback(SoShape::getClassTypeId(), coin_triangle, &stats);
  action.apply(root);
  root->unref();
  stats.ok = true;
  return stats;
}

Stats read_with_loader(const std::string& path) {
  Stats stats;
  MeshSetBuilder builder;
  const auto report = arkin::render::load_vrml_file(path, builder);
  if (!report.ok) {
    stats.error = report.error;
    return stats;
  }
  const MeshSet set = builder.build();
  // Coin counts every instance: the triangles drawn, each instance's through its own transform.
  for (const arkin::render::MeshInstance& inst : set.instances()) {
    const arkin::render::Mesh& mesh = set.meshes()[inst.mesh];
    stats.triangles += mesh.triangle_count;
    for (std::uint32_t t = mesh.first_triangle; t < mesh.first_triangle + mesh.triangle_count; ++t) {
      for (const std::uint32_t v : set.triangles()[t].v) {
        const auto& p = set.vertices()[v].position;
        double q[3];
        for (int r = 0; r < 3; ++r) {
          q[r] = inst.translation[r];
          for (int c = 0; c < 3; ++c) {
            q[r] += static_cast<double>(inst.linear[3 * r + c]) * p[c];
          }
        }
        stats.add(q);
      }
    }
  }
  EXPECT_EQ(stats.triangles, set.drawn_triangle_count());
  stats.ok = true;
  return stats;
}

void expect_agree(const std::string& path) {
  SCOPED_TRACE(path);
  const Stats ours = read_with_loader(path);
  const Stats coin = read_with_coin(path);
  ASSERT_TRUE(ours.ok) << ours.error;
  ASSERT_TRUE(coin.ok) << coin.error;
  ASSERT_GT(coin.triangles, 0u);
  EXPECT_EQ(ours.triangles, coin.triangles);
  double extent = 0;
  for (int a = 0; a < 3; ++a) {
    extent = std::max(extent, coin.max[a] - coin.min[a]);
  }
  const double tolerance = 1e-5 * extent + 1e-6;  // float positions
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(ours.min[a], coin.min[a], tolerance) << "axis " << a;
    EXPECT_NEAR(ours.max[a], coin.max[a], tolerance) << "axis " << a;
  }
}

TEST(CoinReference, EveryCorpusFileAgreesOnTrianglesAndBounds) {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(std::string(ARKIN_RENDER_TEST_DATA) + "/cad_corpus")) {
    if (entry.path().extension() == ".wrl") {
      files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 7u);
  for (const std::string& f : files) {
    expect_agree(f);
  }
}

// A CAD part as exporters write big ones: one IndexedFaceSet, a smooth 200 x 200 quad grid (80,000 triangles).
TEST(CoinReference, BigMeshAgrees) {
  const std::string path = testing::TempDir() + "/coin_reference_big_mesh.wrl";
  {
    std::ofstream out(path);
    const int n = 200;
    out << "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { creaseAngle 1.0 coord Coordinate { point [\n";
    for (int j = 0; j <= n; ++j) {
      for (int i = 0; i <= n; ++i) {
        const double x = i * 0.005, y = j * 0.005;
        out << x << ' ' << y << ' ' << 0.05 * std::sin(6 * x) * std::cos(5 * y) << ",\n";
      }
    }
    out << "] } coordIndex [\n";
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const int a = j * (n + 1) + i;
        out << a << ' ' << a + 1 << ' ' << a + n + 2 << ' ' << a + n + 1 << " -1\n";
      }
    }
    out << "] } }\n";
  }
  expect_agree(path);
  EXPECT_EQ(read_with_loader(path).triangles, 80000u);
}

// A robot of 10^6 triangles (8 links of 125,000, smooth): loads within the capacities, its store's memory
// is the arena the counts imply. Loader only (Coin is not needed to count a grid).
TEST(LargeModel, MillionTriangleRobotLoadsAndReportsItsMemory) {
  const std::string path = testing::TempDir() + "/million_triangles.wrl";
  {
    std::ofstream out(path);
    const int n = 250;  // 250 x 250 quads = 125,000 triangles per link
    out << "#VRML V2.0 utf8\n";
    for (int link = 0; link < 8; ++link) {
      out << "Transform { translation 0 0 " << 0.3 * link << " children Shape { appearance Appearance { material "
          << "Material { diffuseColor 0.8 0.5 " << 0.1 * link << " } } geometry IndexedFaceSet { creaseAngle 0.8 "
          << "coord Coordinate { point [\n";
      for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) {
          const double u = 2 * 3.14159265358979 * i / n, h = 0.25 * j / n;
          out << 0.05 * std::cos(u) << ' ' << 0.05 * std::sin(u) << ' ' << h << ",\n";
        }
      }
      out << "] } coordIndex [\n";
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          const int a = j * (n + 1) + i;
          out << a << ' ' << a + 1 << ' ' << a + n + 2 << ' ' << a + n + 1 << " -1\n";
        }
      }
      out << "] } } }\n";
    }
  }
  MeshSetBuilder builder;
  const std::clock_t cpu0 = std::clock();
  const auto wall0 = std::chrono::steady_clock::now();
  const auto report = arkin::render::load_vrml_file(path, builder);
  ASSERT_TRUE(report.ok) << report.error;
  const MeshSet set = builder.build();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  std::printf("1e6 triangles loaded in %.2f s wall, %.2f s CPU (printed, not asserted)\n", wall_s, cpu_s);
  EXPECT_EQ(set.triangles().size(), 1000000u);
  EXPECT_EQ(set.meshes().size(), 8u);
  EXPECT_LE(set.vertices().size(), 8u * 251u * 251u * 2u);  // smooth: corners shared (seam split at most)
  const std::size_t payload = set.vertices().size() * sizeof(arkin::render::MeshVertex) +
                              set.triangles().size() * sizeof(arkin::render::MeshTriangle) +
                              set.meshes().size() * sizeof(arkin::render::Mesh) +
                              set.instances().size() * sizeof(arkin::render::MeshInstance);
  EXPECT_GE(set.memory_bytes(), payload);
  EXPECT_LE(set.memory_bytes(), payload + 4 * alignof(std::max_align_t));
  std::printf("1e6 triangles: %zu vertices, store %.1f MB\n", set.vertices().size(), set.memory_bytes() / 1e6);
}

// 300 nested Transforms (a Box at each level), beyond the 45 of FreeCAD's arm exports.
TEST(CoinReference, ThreeHundredNestedTransformsAgree) {
  const std::string path = testing::TempDir() + "/coin_reference_deep.wrl";
  {
    std::ofstream out(path);
    out << "#VRML V2.0 utf8\n";
    for (int i = 0; i < 300; ++i) {
      out << "Transform { translation 0.01 0 0.02 rotation 0 0 1 0.01 children [ Shape { geometry Box { size 0.01 "
             "0.02 0.03 } }\n";
    }
    for (int i = 0; i < 300; ++i) {
      out << "] }\n";
    }
  }
  expect_agree(path);
  EXPECT_EQ(read_with_loader(path).triangles, 300u * 12u);
}

}  // namespace
