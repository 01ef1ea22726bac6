#include "chiaro/core/mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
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

void append_node(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, TriangleMesh& out) {
  const aiMatrix4x4 transform = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    const auto base = std::uint32_t(out.vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = transform * mesh->mVertices[v];
      out.vertices.push_back({p.x, p.y, p.z});
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      out.triangles.push_back({base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) append_node(scene, node->mChildren[c], transform, out);
}

}  // namespace

TriangleMesh load_mesh(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error("cannot read mesh '" + path + "': no such file");
  if (std::filesystem::is_directory(path, ec)) throw Error("cannot read mesh '" + path + "': is a directory");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    std::string why = importer.GetErrorString();
    throw Error("cannot read mesh '" + path + "': " + (why.empty() ? "not a mesh file" : why));
  }
  TriangleMesh mesh;
  append_node(scene, scene->mRootNode, aiMatrix4x4(), mesh);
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
