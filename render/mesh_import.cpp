#include "render/mesh_import.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <vector>

namespace arkin::render {

namespace {

bool is_collada(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".dae";
}

struct Flattener {
  const aiScene& scene;
  MeshSetBuilder& builder;
  std::uint16_t body;
  std::string path;
  std::string error;
  std::vector<MeshVertex> vertices;
  std::vector<MeshTriangle> triangles;

  void mesh(const aiMesh& m, const aiMatrix4x4& T) {
    aiMatrix3x3 N(T);  // normals: the inverse transpose of the linear part (a scaled file stays lit right)
    N.Inverse().Transpose();
    aiColor4D diffuse(0.8f, 0.8f, 0.8f, 1.0f);
    float transparency = 0.0f;
    if (m.mMaterialIndex < scene.mNumMaterials) {
      const aiMaterial& material = *scene.mMaterials[m.mMaterialIndex];
      material.Get(AI_MATKEY_COLOR_DIFFUSE, diffuse);
      float opacity = 1.0f;
      if (material.Get(AI_MATKEY_OPACITY, opacity) == AI_SUCCESS) transparency = std::clamp(1.0f - opacity, 0.0f, 1.0f);
    }
    vertices.assign(m.mNumVertices, MeshVertex{});
    for (unsigned i = 0; i < m.mNumVertices; ++i) {
      const aiVector3D p = T * m.mVertices[i];
      aiVector3D n = m.mNormals != nullptr ? N * m.mNormals[i] : aiVector3D(0, 0, 1);
      if (n.Length() > 0) n.Normalize();
      const aiColor4D c = m.mColors[0] != nullptr ? m.mColors[0][i] : diffuse;
      MeshVertex& v = vertices[i];
      v.position[0] = p.x, v.position[1] = p.y, v.position[2] = p.z;
      v.normal[0] = n.x, v.normal[1] = n.y, v.normal[2] = n.z;
      v.color[0] = std::clamp(c.r, 0.0f, 1.0f), v.color[1] = std::clamp(c.g, 0.0f, 1.0f);
      v.color[2] = std::clamp(c.b, 0.0f, 1.0f);
    }
    triangles.clear();
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      const aiFace& face = m.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines (triangulated files have no larger faces)
      triangles.push_back(MeshTriangle{{face.mIndices[0], face.mIndices[1], face.mIndices[2]}});
    }
    if (triangles.empty()) return;
    Mesh description;
    description.body = body;
    // Meshes from CAD and URDF packages are often open or inconsistently wound: draw both sides.
    description.solid = false;
    description.transparency = transparency;
    if (!builder.add_mesh(description, vertices, triangles)) error = path + ": " + builder.error();
  }

  void node(const aiNode& n, const aiMatrix4x4& parent) {
    const aiMatrix4x4 T = parent * n.mTransformation;
    for (unsigned i = 0; i < n.mNumMeshes && error.empty(); ++i) mesh(*scene.mMeshes[n.mMeshes[i]], T);
    for (unsigned i = 0; i < n.mNumChildren && error.empty(); ++i) node(*n.mChildren[i], T);
  }
};

}  // namespace

LoadReport load_mesh_file_assimp(const std::string& path, MeshSetBuilder& builder, std::uint16_t body) {
  LoadReport report;
  Assimp::Importer importer;
  // Points and lines are dropped; faces triangulated; normals made where the file has none.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                     aiProcess_GenSmoothNormals | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0) {
    report.error = path + ": cannot read mesh: " + importer.GetErrorString();
    return report;
  }
  // assimp hands COLLADA scenes over in metres with Y up (it turns Z-up files by -90 degrees about x); a URDF's
  // link frame is Z up, so turn Y back to Z: a Z-up file ends as written, a Y-up file stands up.
  aiMatrix4x4 root;
  if (is_collada(path)) aiMatrix4x4::RotationX(static_cast<float>(3.14159265358979323846 / 2), root);
  const std::size_t meshes_before = builder.mesh_count();
  Flattener flat{*scene, builder, body, path, {}, {}, {}};
  flat.node(*scene->mRootNode, root);
  if (!flat.error.empty()) {
    report.error = flat.error;
    return report;
  }
  if (builder.mesh_count() == meshes_before) {
    report.error = path + ": no triangles in the file";
    return report;
  }
  report.ok = true;
  return report;
}

}  // namespace arkin::render
