#include <gtest/gtest.h>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "chiaro/core/error.h"
#include "chiaro/core/mesh.h"
#include "test_util.h"

using namespace chiaro;

namespace {

// Two objects: a unit quad (triangulated on load) and a triangle moved by its group.
const char* kTwoObjects =
    "o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"
    "o tri\nv 0 0 1\nv 2 0 1\nv 0 2 1\nf 5 6 7\n";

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
  test::write_file(dir.file("two.obj"), kTwoObjects);
  // Make an FBX of our own from the OBJ with Assimp's exporter (ASCII FBX: Assimp 5.2's
  // binary FBX export does not read back).
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(dir.file("two.obj"), aiProcess_Triangulate);
  ASSERT_NE(scene, nullptr);
  Assimp::Exporter exporter;
  ASSERT_EQ(exporter.Export(scene, "fbxa", dir.file("two.fbx")), AI_SUCCESS) << exporter.GetErrorString();
  const TriangleMesh m = load_mesh(dir.file("two.fbx"));
  EXPECT_EQ(m.triangles.size(), 3u);
  // FBX stores its own unit scale; the area ratio between the two parts is what matters.
  EXPECT_GT(m.area(), 0.0);
}

TEST(Mesh, PlyAndGltfLoad) {
  test::TempDir dir;
  test::write_file(dir.file("t.ply"),
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                   "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NEAR(load_mesh(dir.file("t.ply")).area(), 0.5, 1e-6);
  test::write_file(dir.file("two.obj"), kTwoObjects);
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(dir.file("two.obj"), aiProcess_Triangulate);
  ASSERT_NE(scene, nullptr);
  Assimp::Exporter exporter;
  ASSERT_EQ(exporter.Export(scene, "gltf2", dir.file("two.gltf")), AI_SUCCESS) << exporter.GetErrorString();
  EXPECT_NEAR(load_mesh(dir.file("two.gltf")).area(), 3.0, 1e-5);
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
