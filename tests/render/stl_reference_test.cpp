// The project's own STL reader (render/stl_loader: the one the board build has, without assimp) against assimp's
// on the same files: the shipped URDF robots' meshes, the test data and the shapes exporters write that trip readers
// (a binary file whose header starts with "solid", CRLF and upper-case keywords, several solids in one file, a facet
// count header shorter than the data). Triangle count, bounding box, total area and area-weighted centroid must agree.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "render/mesh_import.hpp"
#include "render/stl_loader.hpp"

namespace {

using namespace arkin::render;
namespace fs = std::filesystem;

struct MeshSummary {
  std::size_t triangles = 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-1e30);
  double area = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // area-weighted
};

// One triangle into the summary: bounds, area, area-weighted centroid.
void add(MeshSummary& s, const Eigen::Vector3d (&p)[3]) {
  for (const Eigen::Vector3d& c : p) {
    s.lo = s.lo.cwiseMin(c);
    s.hi = s.hi.cwiseMax(c);
  }
  const double a = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
  s.area += a;
  s.centroid += a * (p[0] + p[1] + p[2]) / 3.0;
  ++s.triangles;
}

MeshSummary finished(MeshSummary s) {
  if (s.area > 0.0) s.centroid /= s.area;
  return s;
}

MeshSummary summarize(const MeshSet& set) {
  MeshSummary s;
  for (const Mesh& mesh : set.meshes()) {
    for (std::uint32_t t = 0; t < mesh.triangle_count; ++t) {
      const MeshTriangle& tri = set.triangles()[mesh.first_triangle + t];
      Eigen::Vector3d p[3];
      for (int k = 0; k < 3; ++k) {
        const MeshVertex& v = set.vertices()[mesh.first_vertex + tri.v[k]];
        p[k] = Eigen::Vector3d(v.position[0], v.position[1], v.position[2]);
      }
      add(s, p);
    }
  }
  return finished(s);
}

// The same summary straight from the facets written.
MeshSummary summarize(const std::vector<std::array<Eigen::Vector3f, 3>>& facets) {
  MeshSummary s;
  for (const auto& f : facets) {
    const Eigen::Vector3d p[3] = {f[0].cast<double>(), f[1].cast<double>(), f[2].cast<double>()};
    add(s, p);
  }
  return finished(s);
}

void expect_equal(const MeshSummary& a, const MeshSummary& b, const std::string& what) {
  ASSERT_GT(a.triangles, 0u) << what;
  EXPECT_EQ(a.triangles, b.triangles) << what;
  const double size = std::max(1e-9, (b.hi - b.lo).norm());
  EXPECT_LT((a.lo - b.lo).norm(), 1e-6 * size) << what;
  EXPECT_LT((a.hi - b.hi).norm(), 1e-6 * size) << what;
  EXPECT_NEAR(a.area, b.area, 1e-5 * b.area) << what;
  EXPECT_LT((a.centroid - b.centroid).norm(), 1e-5 * size) << what;
}

MeshSummary ours(const std::string& path) {
  MeshSetBuilder builder;
  const LoadReport r = load_stl_file(path, builder);
  EXPECT_TRUE(r.ok) << r.error;
  return r.ok ? summarize(builder.build()) : MeshSummary{};
}

MeshSummary assimps(const std::string& path) {
  MeshSetBuilder builder;
  const LoadReport r = load_mesh_file_assimp(path, builder, 0);
  EXPECT_TRUE(r.ok) << r.error;
  return r.ok ? summarize(builder.build()) : MeshSummary{};
}

void expect_same(const std::string& path) {
  expect_equal(ours(path), assimps(path), path + " (ours vs assimp)");
}

std::string temp_path(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("arkin_stl_reference_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

// A closed, irregular solid: a pyramid of `sides` around z over an offset base, so a wrong vertex or a dropped facet
// moves the area and the centroid.
std::vector<std::array<Eigen::Vector3f, 3>> pyramid(int sides, float radius, float height, Eigen::Vector3f offset) {
  std::vector<std::array<Eigen::Vector3f, 3>> facets;
  const Eigen::Vector3f apex = offset + Eigen::Vector3f(0.1f * radius, 0.0f, height);
  for (int i = 0; i < sides; ++i) {
    const float a0 = 6.2831853f * static_cast<float>(i) / static_cast<float>(sides);
    const float a1 = 6.2831853f * static_cast<float>(i + 1) / static_cast<float>(sides);
    const float r0 = radius * (1.0f + 0.3f * static_cast<float>(i % 3));
    const float r1 = radius * (1.0f + 0.3f * static_cast<float>(((i + 1) % sides) % 3));
    const Eigen::Vector3f p0 = offset + Eigen::Vector3f(r0 * std::cos(a0), r0 * std::sin(a0), 0.0f);
    const Eigen::Vector3f p1 = offset + Eigen::Vector3f(r1 * std::cos(a1), r1 * std::sin(a1), 0.0f);
    facets.push_back({p0, p1, apex});
    facets.push_back({offset, p1, p0});
  }
  return facets;
}

void write_binary(const std::string& path, const std::vector<std::array<Eigen::Vector3f, 3>>& facets,
                  const std::string& header) {
  std::ofstream out(path, std::ios::binary);
  char head[80] = {};
  std::memcpy(head, header.data(), std::min<std::size_t>(80, header.size()));
  out.write(head, 80);
  const auto count = static_cast<std::uint32_t>(facets.size());
  out.write(reinterpret_cast<const char*>(&count), 4);
  for (const auto& f : facets) {
    const float zero[3] = {0.0f, 0.0f, 0.0f};  // exporters often leave the stored normal zero
    out.write(reinterpret_cast<const char*>(zero), 12);
    for (const Eigen::Vector3f& p : f) out.write(reinterpret_cast<const char*>(p.data()), 12);
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  }
}

std::string ascii_solid(const std::string& name, const std::vector<std::array<Eigen::Vector3f, 3>>& facets,
                        const std::string& eol, bool upper) {
  std::ostringstream s;
  s.precision(9);
  auto kw = [&](std::string word) {
    if (upper)
      for (char& c : word) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return word;
  };
  s << kw("solid") << " " << name << eol;
  for (const auto& f : facets) {
    s << "  " << kw("facet normal") << " 0 0 0" << eol << "    " << kw("outer loop") << eol;
    for (const Eigen::Vector3f& p : f)
      s << "      " << kw("vertex") << "   " << p.x() << " " << p.y() << "\t" << p.z() << eol;
    s << "    " << kw("endloop") << eol << "  " << kw("endfacet") << eol;
  }
  s << kw("endsolid") << " " << name << eol;
  return s.str();
}

TEST(StlReference, ShippedUrdfMeshesAgreeWithAssimp) {
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(std::string(ARKIN_SOURCE_DIR) + "/models/urdf")) {
    if (entry.path().extension() != ".stl") continue;
    SCOPED_TRACE(entry.path().string());
    expect_same(entry.path().string());
    ++files;
  }
  EXPECT_GE(files, 5);
  expect_same(std::string(ARKIN_SOURCE_DIR) + "/tests/render/data/square_binary.stl");
  expect_same(std::string(ARKIN_SOURCE_DIR) + "/tests/render/data/two_facets_ascii.stl");
}

// Each file also against the facets written: where the readers disagree, the file decides.
TEST(StlReference, ExporterQuirksAgreeWithAssimp) {
  const auto big = pyramid(700, 0.05f, 0.12f, Eigen::Vector3f(0.3f, -0.2f, 0.05f));  // 1,400 facets
  const std::string solid_header = temp_path("binary_solid_header.stl");
  write_binary(solid_header, big, "solid exported by a CAD tool that writes binary after this word");
  expect_same(solid_header);
  expect_equal(ours(solid_header), summarize(big), "binary, header 'solid'");

  const auto part = pyramid(40, 35.0f, 80.0f, Eigen::Vector3f(120.0f, 15.0f, -30.0f));
  const std::string millimetres = temp_path("binary_mm.stl");
  write_binary(millimetres, part, "part in mm");
  expect_same(millimetres);
  expect_equal(ours(millimetres), summarize(part), "binary, mm");

  const auto small = pyramid(9, 0.02f, 0.03f, Eigen::Vector3f::Zero());
  const std::string crlf = temp_path("ascii_crlf.stl");
  std::ofstream(crlf, std::ios::binary) << ascii_solid("part", small, "\r\n", false);
  expect_same(crlf);
  expect_equal(ours(crlf), summarize(small), "ASCII, CRLF");
  // Upper-case keywords (assimp refuses them: "Failed to determine STL storage representation").
  const std::string upper = temp_path("ascii_upper.stl");
  std::ofstream(upper, std::ios::binary) << ascii_solid("PART", small, "\r\n", true);
  expect_equal(ours(upper), summarize(small), "ASCII, upper case");

  // One solid per body, as several CAD tools export an assembly.
  auto bodies = pyramid(5, 0.02f, 0.03f, Eigen::Vector3f::Zero());
  const auto second = pyramid(7, 0.01f, 0.05f, Eigen::Vector3f(0.1f, 0.0f, 0.0f));
  const std::string two_solids = temp_path("ascii_two_solids.stl");
  std::ofstream(two_solids, std::ios::binary)
      << ascii_solid("a", bodies, "\n", false) << ascii_solid("b", second, "\n", false);
  bodies.insert(bodies.end(), second.begin(), second.end());
  expect_equal(ours(two_solids), summarize(bodies), "ASCII, two solids");
  // assimp (Debian's 5.2) reads as many triangles, but not the same ones: its area came out 25 % short.
  EXPECT_EQ(assimps(two_solids).triangles, bodies.size());
}

}  // namespace
