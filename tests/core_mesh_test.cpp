#include <gtest/gtest.h>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "chiaro/core/error.h"
#include "chiaro/core/mesh.h"
#include "helpers.h"

using namespace chiaro;

namespace {

// Two objects: a unit quad (triangulated on load) and a triangle moved by its group.
const char* kTwoObjects =
    "o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"
    "o tri\nv 0 0 1\nv 2 0 1\nv 0 2 1\nf 5 6 7\n";

// Converts kTwoObjects to another format with Assimp's exporter: test files of our own.
std::string export_two_objects(const test::TempDir& dir, const char* format, const std::string& name) {
  test::write_file(dir.file("two.obj"), kTwoObjects);
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(dir.file("two.obj"), aiProcess_Triangulate);
  if (!scene) ADD_FAILURE() << importer.GetErrorString();
  Assimp::Exporter exporter;
  if (!scene || exporter.Export(scene, format, dir.file(name)) != AI_SUCCESS) ADD_FAILURE() << exporter.GetErrorString();
  return dir.file(name);
}

std::string mesh_error(const std::string& path) {
  try {
    load_mesh(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Mesh, ObjMeshesMergedAndTriangulated) {
  test::TempDir dir;
  test::write_file(dir.file("two.obj"), kTwoObjects);
  const TriangleMesh m = load_mesh(dir.file("two.obj"));
  EXPECT_EQ(m.triangles.size(), 3u);       // quad -> 2 triangles, plus 1
  EXPECT_NEAR(m.area(), 1.0 + 2.0, 1e-6);  // unit quad + right triangle with legs 2
}

TEST(Mesh, FbxLoads) {
  test::TempDir dir;
  // ASCII FBX: Assimp 5.2's binary FBX export does not read back.
  const TriangleMesh m = load_mesh(export_two_objects(dir, "fbxa", "two.fbx"));
  EXPECT_EQ(m.triangles.size(), 3u);
  EXPECT_NEAR(m.area(), 3.0, 1e-4);
}

TEST(Mesh, PlyAndGltfLoad) {
  test::TempDir dir;
  test::write_file(dir.file("t.ply"),
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                   "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NEAR(load_mesh(dir.file("t.ply")).area(), 0.5, 1e-6);
  EXPECT_NEAR(load_mesh(export_two_objects(dir, "gltf2", "two.gltf")).area(), 3.0, 1e-5);
}

TEST(Mesh, BadInputsNameTheFile) {
  test::TempDir dir;
  EXPECT_NE(mesh_error(dir.file("missing.obj")).find("missing.obj': no such file"), std::string::npos);
  test::write_file(dir.file("corrupt.fbx"), "Kaydara FBX Binary  \x00\x1a\x00 garbage garbage");
  EXPECT_NE(mesh_error(dir.file("corrupt.fbx")).find("corrupt.fbx"), std::string::npos);
  test::write_file(dir.file("lines.obj"), "v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2\nl 2 3\n");
  EXPECT_NE(mesh_error(dir.file("lines.obj")).find("lines.obj"), std::string::npos);
  test::write_file(dir.file("flat.obj"), "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  EXPECT_NE(mesh_error(dir.file("flat.obj")).find("zero surface area"), std::string::npos);
  EXPECT_NE(mesh_error(dir.path().string()).find("is a directory"), std::string::npos);
}

TEST(Mesh, RealLeavesAndFbxLoad) {
  CHIARO_REQUIRE_SHARED_DATA(data);
  for (const char* f : {"/leaves/helios_bean_leaf/BeanLeaf_unifoliate.obj",
                        "/leaves/helios_strawberry_leaf/StrawberryLeaf.obj", "/meshes/assimp_spider.fbx",
                        "/meshes/assimp_Wuson.ply"}) {
    SCOPED_TRACE(f);
    const TriangleMesh m = load_mesh(data + f);
    EXPECT_GT(m.triangles.size(), 10u);
    EXPECT_GT(m.area(), 0.0);
  }
}
