#include "render/stl_loader.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace {

using arkin::render::load_stl_bytes;
using arkin::render::load_stl_file;
using arkin::render::MeshSetBuilder;

std::string data(const std::string& name) {
  return std::string(ARKIN_RENDER_TEST_DATA) + "/" + name;
}
bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(StlLoader, AsciiFacetsKeepWindingAndGetFlatNormals) {
  MeshSetBuilder builder;
  const auto r = load_stl_file(data("two_facets_ascii.stl"), builder);
  ASSERT_TRUE(r.ok) << r.error;
  const auto set = builder.build();
  ASSERT_EQ(set.triangles().size(), 2u);
  // Second facet has a zero stored normal; ours comes from the winding: (0,1,0)x(0,0,1) = +x.
  EXPECT_FLOAT_EQ(set.vertices()[3].normal[0], 1.0f);
  EXPECT_FLOAT_EQ(set.vertices()[0].normal[2], 1.0f);
}

TEST(StlLoader, BinaryIsDetectedBySizeEvenWhenTheHeaderSaysSolid) {
  MeshSetBuilder builder;
  arkin::render::StlOptions options;
  options.scale = 0.001f;  // millimetres
  options.body = 3;
  const auto r = load_stl_file(data("square_binary.stl"), builder, options);
  ASSERT_TRUE(r.ok) << r.error;
  const auto set = builder.build();
  ASSERT_EQ(set.triangles().size(), 2u);
  EXPECT_EQ(set.vertices().size(), 4u);  // the square's two facets share the diagonal's corners
  EXPECT_EQ(set.meshes()[0].body, 3);
  EXPECT_EQ(set.body_count(), 4);
  EXPECT_FLOAT_EQ(set.meshes()[0].bounds_max[0], 0.001f);
}

TEST(StlLoader, TruncatedAndOversizedInputsAreErrors) {
  std::vector<std::uint8_t> bytes(84 + 50 * 2 - 7, 0);
  const std::uint32_t count = 2;
  std::memcpy(bytes.data() + 80, &count, 4);
  MeshSetBuilder builder;
  const auto truncated = load_stl_bytes(bytes, "cut.stl", builder);
  EXPECT_FALSE(truncated.ok);
  EXPECT_TRUE(contains(truncated.error, "cut.stl: binary STL header says 2 triangles")) << truncated.error;

  arkin::render::MeshCapacity small;
  small.max_triangles = 1;
  MeshSetBuilder tiny(small);
  const auto big = load_stl_file(data("square_binary.stl"), tiny);
  EXPECT_FALSE(big.ok);
  EXPECT_TRUE(contains(big.error, "model too large: 2 triangles, capacity 1")) << big.error;

  const std::string ascii = "solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0";
  const auto cut =
      load_stl_bytes({reinterpret_cast<const std::uint8_t*>(ascii.data()), ascii.size()}, "cut_ascii.stl", builder);
  EXPECT_FALSE(cut.ok);
  EXPECT_TRUE(contains(cut.error, "cut_ascii.stl:5: expected 'vertex x y z'")) << cut.error;

  const std::string junk = "hello";
  const auto bad =
      load_stl_bytes({reinterpret_cast<const std::uint8_t*>(junk.data()), junk.size()}, "junk.stl", builder);
  EXPECT_FALSE(bad.ok);
}

}  // namespace

// Several CAD tools write one solid per body, some in upper case: all of them are read, in any case.
TEST(StlLoader, SeveralSolidsAndUpperCaseKeywordsAreRead) {
  const std::string facet =
      "facet normal 0 0 0\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n";
  std::string upper = "SOLID A\r\n" + facet + "ENDSOLID A\r\n";
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const std::string text = upper + "solid b\n" + facet + facet + "endsolid b\n";
  MeshSetBuilder builder;
  const auto r = load_stl_bytes({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}, "two.stl", builder);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(builder.build().triangles().size(), 3u);

  const std::string trailing = "solid a\n" + facet + "endsolid a\ngarbage\n";
  MeshSetBuilder other;
  const auto bad =
      load_stl_bytes({reinterpret_cast<const std::uint8_t*>(trailing.data()), trailing.size()}, "tail.stl", other);
  EXPECT_FALSE(bad.ok);
  EXPECT_TRUE(contains(bad.error, "tail.stl:10: expected 'solid' or the end of the file")) << bad.error;
}
