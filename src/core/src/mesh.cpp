#include "chiaro/core/mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <cmath>
#include <filesystem>

#include "chiaro/core/error.h"

namespace chiaro {

double TriangleMesh::area() const {
  double total = 0.0;
  for (const auto& t : triangles) {
    const Vec3f &a = vertices[t[0]], &b = vertices[t[1]], &c = vertices[t[2]];
    const double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
    const double vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
    const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
    total += 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
  }
  return total;
}

namespace {

void append_node(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, TriangleMesh& out,
                 bool& all_uvs) {
  const aiMatrix4x4 transform = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    const auto base = std::uint32_t(out.vertices.size());
    const bool has_uv = mesh->HasTextureCoords(0);
    // Normals transform with the inverse transpose of the node's linear part.
    aiMatrix3x3 normal_matrix(transform);
    normal_matrix = normal_matrix.Inverse().Transpose();
    all_uvs = all_uvs && has_uv;
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = transform * mesh->mVertices[v];
      out.vertices.push_back({p.x, p.y, p.z});
      aiVector3D n = mesh->HasNormals() ? normal_matrix * mesh->mNormals[v] : aiVector3D(0, 0, 0);
      const float nl = n.Length();
      if (nl > 0 && std::isfinite(nl)) n /= nl;
      out.normals.push_back({n.x, n.y, n.z});
      if (has_uv) {
        out.uvs.push_back({mesh->mTextureCoords[0][v].x, mesh->mTextureCoords[0][v].y});
      } else {
        out.uvs.push_back({0.0f, 0.0f});
      }
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      out.triangles.push_back({base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) {
    append_node(scene, node->mChildren[c], transform, out, all_uvs);
  }
}

}  // namespace

TriangleMesh load_mesh(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error("cannot read mesh '" + path + "': no such file");
  if (std::filesystem::is_directory(path, ec)) throw Error("cannot read mesh '" + path + "': is a directory");
  Assimp::Importer importer;
  importer.SetPropertyFloat(AI_CONFIG_PP_GSN_MAX_SMOOTHING_ANGLE, 60.0f);
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_GenSmoothNormals |
                                                     aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    std::string why = importer.GetErrorString();
    throw Error("cannot read mesh '" + path + "': " + (why.empty() ? "not a mesh file" : why));
  }
  TriangleMesh mesh;
  bool all_uvs = true;
  append_node(scene, scene->mRootNode, aiMatrix4x4(), mesh, all_uvs);
  if (!all_uvs) mesh.uvs.clear();
  if (mesh.triangles.empty()) throw Error("mesh '" + path + "' has no triangles");
  for (const Vec3f& v : mesh.vertices) {
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
      throw Error("mesh '" + path + "' has non-finite vertex coordinates");
    }
  }
  if (!(mesh.area() > 0.0)) throw Error("mesh '" + path + "' has zero surface area");
  return mesh;
}

}  // namespace chiaro
