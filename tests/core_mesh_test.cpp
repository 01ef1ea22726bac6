#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <thread>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "chiaro/core/error.h"
#include "chiaro/core/mesh.h"
#include "helpers.h"
#include "hostile_inputs.h"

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
  return test::error_of([&] { load_mesh(path); });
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
  // ASCII FBX: Assimp 5.2's binary FBX export does not read back. Its exporter declares
  // centimetres (UnitScaleFactor 1), so the file's 3 square units are 3 cm^2 in metres.
  const TriangleMesh m = load_mesh(export_two_objects(dir, "fbxa", "two.fbx"));
  EXPECT_EQ(m.triangles.size(), 3u);
  EXPECT_NEAR(m.area(), 3.0e-4, 1e-8);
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

// --- Hostile inputs: hangs, aborts, formats, sizes, units -----------------------------------

namespace {

// load_mesh in a child process: a hang (killed after `seconds`) or an abort fails the test
// instead of ending the suite. Returns the Error's message, "loaded", "hang" or "signal N".
std::string isolated_mesh_error(const std::string& path, int seconds = 10) {
  int fds[2];
  if (::pipe(fds) != 0) return "pipe failed";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    std::string message = "loaded";
    try {
      load_mesh(path);
    } catch (const Error& e) {
      message = e.kind() == ErrorKind::Input ? e.what() : std::string("not an input error: ") + e.what();
    } catch (...) {
      message = "unexpected exception";
    }
    (void)!::write(fds[1], message.data(), message.size());
    ::_exit(0);
  }
  ::close(fds[1]);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  int status = 0;
  std::string result;
  for (;;) {
    if (::waitpid(pid, &status, WNOHANG) == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      ::close(fds[0]);
      return "hang";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) result.append(buf, std::size_t(n));
  ::close(fds[0]);
  if (WIFSIGNALED(status)) return "signal " + std::to_string(WTERMSIG(status));
  return result;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(MeshHardening, PlyCutInsideItsHeaderIsRefusedNotAHang) {
  // Old code: Assimp spun at 100% CPU forever on most of these prefixes.
  test::TempDir dir;
  const std::string header = test::kPlyHeader;
  const std::string path = dir.file("cut.ply");
  for (std::size_t n = 4; n < header.size(); n += 9) {
    SCOPED_TRACE(header.substr(0, n));
    test::write_file(path, header.substr(0, n));
    const std::string e = isolated_mesh_error(path);
    ASSERT_TRUE(contains(e, "cut.ply")) << e;
  }
  test::write_file(path, header.substr(0, 60));
  EXPECT_TRUE(contains(isolated_mesh_error(path), "no end_header"));
}

TEST(MeshHardening, PlyHeaderMustBeTextEndedByItsOwnLine) {
  // Found by fuzz_mesh: a binary PLY with a NUL inside a comment and "end_header" only as
  // the end of another line made Assimp's reader crash (SIGSEGV) on the data.
  test::TempDir dir;
  const std::string body = std::string(test::kPlyHeader).substr(std::string("ply\n").size());
  test::write_file(dir.file("nul.ply"), "ply\ncomment a" + std::string(1, '\0') + "b\n" + body + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  std::string e = isolated_mesh_error(dir.file("nul.ply"));
  EXPECT_TRUE(contains(e, "nul.ply") && contains(e, "control byte (0x00)")) << e;
  test::write_file(dir.file("inline.ply"), "ply\nformat ascii 1.0\ncomment matend_header\n");
  e = isolated_mesh_error(dir.file("inline.ply"));
  EXPECT_TRUE(contains(e, "inline.ply") && contains(e, "no end_header")) << e;
  test::write_file(dir.file("novert.ply"), "ply\nformat ascii 1.0\nend_header\n");
  e = isolated_mesh_error(dir.file("novert.ply"));
  EXPECT_TRUE(contains(e, "novert.ply") && contains(e, "no vertices")) << e;
  // CRLF headers are fine.
  std::string crlf;
  for (char c : test::ply_triangle()) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  test::write_file(dir.file("crlf.ply"), crlf);
  EXPECT_EQ(isolated_mesh_error(dir.file("crlf.ply")), "loaded");
}

TEST(MeshHardening, BadPlyListCountsAreRefusedNotAnAbort) {
  // Old code: a negative count became a face without indices, and Assimp's triangulation
  // aborted the process (SIGABRT, an assertion).
  test::TempDir dir;
  test::write_file(dir.file("neg.ply"), test::ply_triangle("-3 0 1 2\n"));
  std::string e = isolated_mesh_error(dir.file("neg.ply"));
  EXPECT_TRUE(contains(e, "neg.ply") && contains(e, "list count -3")) << e;
  test::write_file(dir.file("zero.ply"), test::ply_triangle("0\n"));
  e = isolated_mesh_error(dir.file("zero.ply"));
  EXPECT_TRUE(contains(e, "zero.ply")) << e;
  for (std::int32_t count : {-1, -2147483647, 2147483647, 70000}) {
    SCOPED_TRACE(count);
    test::write_file(dir.file("bin.ply"), test::binary_ply_with_count(count));
    e = isolated_mesh_error(dir.file("bin.ply"));
    EXPECT_TRUE(contains(e, "bin.ply") && contains(e, "list count")) << e;
  }
  test::write_file(dir.file("ok.ply"), test::binary_ply_with_count(3));
  EXPECT_EQ(isolated_mesh_error(dir.file("ok.ply")), "loaded");
  // An index past the vertices is caught before triangulation too.
  test::write_file(dir.file("far.ply"), test::ply_triangle("3 0 1 7\n"));
  e = isolated_mesh_error(dir.file("far.ply"));
  EXPECT_TRUE(contains(e, "far.ply")) << e;
}

TEST(MeshHardening, PlyDeclaredCountsMustFitTheFile) {
  test::TempDir dir;
  std::string big = test::ply_triangle();
  big.replace(big.find("vertex 3"), 8, "vertex 4000000000");
  test::write_file(dir.file("big.ply"), big);
  std::string e = isolated_mesh_error(dir.file("big.ply"));
  EXPECT_TRUE(contains(e, "big.ply") && contains(e, "more than the file holds")) << e;
  // Lines without a keyword are skipped, as Assimp does (Blender 2.4 wrote its comment so).
  std::string blender = test::ply_triangle();
  blender.insert(blender.find("element"), "Created by Blender3D 247 - www.blender.org, source file: \n");
  test::write_file(dir.file("blender.ply"), blender);
  EXPECT_EQ(isolated_mesh_error(dir.file("blender.ply")), "loaded");
  // Declared records missing at the end: the file is cut.
  const std::string whole = test::ply_triangle();
  test::write_file(dir.file("short.ply"), whole.substr(0, whole.size() - 4));
  e = isolated_mesh_error(dir.file("short.ply"));
  EXPECT_TRUE(contains(e, "short.ply") && contains(e, "cut")) << e;
  // An unknown keyword or type in the header.
  std::string odd = test::ply_triangle();
  odd.replace(odd.find("property float y"), 16, "property quux y");
  test::write_file(dir.file("odd.ply"), odd);
  EXPECT_TRUE(contains(isolated_mesh_error(dir.file("odd.ply")), "unknown property type"));
}

TEST(MeshHardening, UnsupportedFormatsAreRefusedByName) {
  // Old code: any format Assimp reads (OFF, X, MD2, ... ~40 parsers) was accepted.
  test::TempDir dir;
  test::write_file(dir.file("t.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  std::string e = isolated_mesh_error(dir.file("t.off"));
  EXPECT_TRUE(contains(e, "t.off") && contains(e, "unsupported mesh format '.off'") && contains(e, "OBJ, PLY")) << e;
  test::write_file(dir.file("noext"), kTwoObjects);
  EXPECT_TRUE(contains(isolated_mesh_error(dir.file("noext")), "unsupported mesh format"));
}

TEST(MeshHardening, ContentMustMatchTheExtension) {
  test::TempDir dir;
  test::write_file(dir.file("obj.ply"), kTwoObjects);
  EXPECT_TRUE(contains(isolated_mesh_error(dir.file("obj.ply")), "obj.ply"));
  test::write_file(dir.file("ply.stl"), test::ply_triangle());
  std::string e = isolated_mesh_error(dir.file("ply.stl"));
  EXPECT_TRUE(contains(e, "ply.stl") && contains(e, "not a valid STL file")) << e;
  static const char kBinary[] = "v 0 0 0\n\0\0\x01\x02garbage";
  test::write_file(dir.file("bin.obj"), std::string(kBinary, sizeof kBinary - 1));
  e = isolated_mesh_error(dir.file("bin.obj"));
  EXPECT_TRUE(contains(e, "bin.obj") && contains(e, "not a valid OBJ file")) << e;
  test::write_file(dir.file("x.glb"), "glTF\x02\0\0\0\xff\xff\0\0 and nothing");
  EXPECT_TRUE(contains(isolated_mesh_error(dir.file("x.glb")), "not a valid GLB file"));
  test::write_file(dir.file("x.dae"), "<html></html>");
  EXPECT_TRUE(contains(isolated_mesh_error(dir.file("x.dae")), "not a valid DAE file"));
  test::write_file(dir.file("x.3ds"), "MMxxxxxxxxxx");
  EXPECT_TRUE(contains(isolated_mesh_error(dir.file("x.3ds")), "x.3ds"));
  // The supported formats still load: STL and DAE made by Assimp's exporter.
  EXPECT_NEAR(load_mesh(export_two_objects(dir, "stl", "two.stl")).area(), 3.0, 1e-5);
  EXPECT_NEAR(load_mesh(export_two_objects(dir, "stlb", "twob.stl")).area(), 3.0, 1e-5);
  EXPECT_NEAR(load_mesh(export_two_objects(dir, "collada", "two.dae")).area(), 3.0, 1e-5);
  EXPECT_NEAR(load_mesh(export_two_objects(dir, "glb2", "two.glb")).area(), 3.0, 1e-5);
  EXPECT_NEAR(load_mesh(export_two_objects(dir, "3ds", "two.3ds")).area(), 3.0, 1e-5);
}

TEST(MeshHardening, FilesOverTheSizeCapAreRefused) {
  test::TempDir dir;
  {
    test::write_file(dir.file("huge.obj"), kTwoObjects);
    std::filesystem::resize_file(dir.file("huge.obj"), kMaxMeshFileBytes + 1);  // sparse: no disk used
  }
  const std::string e = isolated_mesh_error(dir.file("huge.obj"), 30);
  EXPECT_TRUE(contains(e, "huge.obj") && contains(e, "more than the 268435456")) << e;
}

TEST(MeshHardening, FbxLengthsAreMetres) {
  // FBX's UnitScaleFactor is centimetres per file unit. Old code: a card of 200 x 100 in a
  // centimetre file (UnitScaleFactor 1, what 3D tools export by default) loaded 100 times too
  // large, as 200 x 100 metres.
  test::TempDir dir;
  test::write_file(dir.file("cm.fbx"), test::fbx_card(200, 100, 1));
  EXPECT_NEAR(load_mesh(dir.file("cm.fbx")).area(), 2.0, 1e-4);  // 2 m x 1 m
  test::write_file(dir.file("m.fbx"), test::fbx_card(2, 1, 100));
  EXPECT_NEAR(load_mesh(dir.file("m.fbx")).area(), 2.0, 1e-4);
  test::write_file(dir.file("in.fbx"), test::fbx_card(100, 50, 2.54));  // inches
  EXPECT_NEAR(load_mesh(dir.file("in.fbx")).area(), 2.54 * 1.27, 1e-4);  // 2.54 m x 1.27 m
  // Formats without units keep the file's numbers.
  test::write_file(dir.file("big.obj"), "v 0 0 0\nv 200 0 0\nv 200 100 0\nv 0 100 0\nf 1 2 3 4\n");
  EXPECT_NEAR(load_mesh(dir.file("big.obj")).area(), 20000.0, 1e-2);
}

// A truncated ASCII STL (cut inside a facet, or without its endsolid) is refused, naming
// the line; Assimp took it for the facets it had read.
TEST(MeshHardening, TruncatedAsciiStlIsRefused) {
  test::TempDir dir;
  const std::string facet =
      " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 1 1 0\n  endloop\n endfacet\n";
  const std::string whole = "solid s\n" + facet + facet + "endsolid s\n";
  test::write_file(dir.file("whole.stl"), whole);
  EXPECT_NEAR(load_mesh(dir.file("whole.stl")).area(), 1.0, 1e-6);  // two copies of one triangle of area 0.5
  const std::pair<std::string, std::string> cut[] = {
      {whole.substr(0, whole.find("endsolid")), "no 'endsolid'"},         // no endsolid
      {whole.substr(0, whole.rfind("vertex 1 1 0")), "inside a facet"},   // cut inside the second facet
      {whole.substr(0, whole.rfind("vertex 1 1 0") + 9), "3 numbers"},   // cut inside a vertex
      {"solid s\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n  endloop\n endfacet\nendsolid\n",
       "a loop of 2 vertices"},
  };
  for (const auto& [text, why] : cut) {
    test::write_file(dir.file("cut.stl"), text);
    const std::string e = isolated_mesh_error(dir.file("cut.stl"));
    EXPECT_TRUE(contains(e, "cut.stl") && contains(e, "not a valid ASCII STL file") && contains(e, why)) << e;
    EXPECT_TRUE(contains(e, "(line ")) << e;
  }
}
