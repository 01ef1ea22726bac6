// Writes the mesh seed corpus of fuzz_mesh (tests/fuzz/make_corpus.sh): one small scene —
// a quad, a triangle and a textured-looking UV set — exported by Assimp to every mesh
// format chiaro reads. Each file is prefixed with the byte that makes fuzz_mesh pick its
// extension. Usage: fuzz_export_meshes OUT_DIR
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace {

const char* kObj =
    "o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n"
    "o tri\nv 0 0 1\nv 2 0 1\nv 0 2 1\nvt 0 0\nvt 1 0\nvt 0 1\nf 5/5 6/6 7/7\n";

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_prefixed(const std::filesystem::path& out, char prefix, const std::string& bytes) {
  std::ofstream f(out, std::ios::binary);
  f.put(prefix);
  f << bytes;
}

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < in.size(); i += 3) {
    unsigned v = unsigned(static_cast<unsigned char>(in[i])) << 16;
    if (i + 1 < in.size()) v |= unsigned(static_cast<unsigned char>(in[i + 1])) << 8;
    if (i + 2 < in.size()) v |= unsigned(static_cast<unsigned char>(in[i + 2]));
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? k[v & 63] : '=';
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_export_meshes OUT_DIR\n");
    return 2;
  }
  const fs::path out(argv[1]);
  const fs::path tmp = fs::temp_directory_path() / "chiaro-export-meshes";
  fs::create_directories(out);
  fs::create_directories(tmp);
  std::ofstream(tmp / "two.obj") << kObj;
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile((tmp / "two.obj").string(), aiProcess_Triangulate);
  if (!scene) {
    std::fprintf(stderr, "%s\n", importer.GetErrorString());
    return 1;
  }
  // fuzz_mesh's extensions: 0 obj, 1 ply, 2 fbx, 3 gltf, 4 glb, 5 stl, 6 dae, 7 3ds.
  struct Format { const char* id; const char* file; char prefix; };
  const Format formats[] = {{"obj", "two.obj", 0},   {"ply", "two.ply", 1},   {"plyb", "twob.ply", 1},
                            {"fbx", "two.fbx", 2},   {"fbxa", "twoa.fbx", 2}, {"gltf2", "two.gltf", 3},
                            {"glb2", "two.glb", 4},  {"stl", "two.stl", 5},   {"stlb", "twob.stl", 5},
                            {"collada", "two.dae", 6}, {"3ds", "two.3ds", 7}};
  Assimp::Exporter exporter;
  for (const Format& f : formats) {
    const fs::path file = tmp / "export" / f.file;
    fs::create_directories(file.parent_path());
    if (exporter.Export(scene, f.id, file.string()) != AI_SUCCESS) {
      std::fprintf(stderr, "export %s: %s\n", f.id, exporter.GetErrorString());
      return 1;
    }
    std::string bytes = slurp(file);
    if (std::string(f.id) == "gltf2") {  // one file: the buffer as a data URI
      const std::string bin = slurp(tmp / "export" / "two.bin");
      const std::string uri = "\"two.bin\"";
      const auto at = bytes.find(uri);
      if (at == std::string::npos) {
        std::fprintf(stderr, "gltf2: no buffer uri\n");
        return 1;
      }
      bytes.replace(at, uri.size(), "\"data:application/octet-stream;base64," + base64(bin) + "\"");
    }
    write_prefixed(out / (std::string(f.id) + ".seed"), f.prefix, bytes);
  }
  write_prefixed(out / "obj_text.seed", 0, kObj);
  fs::remove_all(tmp);
  return 0;
}
