#include "chiaro/core/mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "chiaro/core/image.h"
#include "chiaro/core/quiet.h"

namespace chiaro {

double TriangleMesh::area() const {
  double total = 0.0;
  for (const auto& t : triangles) {
    const Vec3 &a = vertices[t[0]], &b = vertices[t[1]], &c = vertices[t[2]];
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

// --- What chiaro hands to Assimp -----------------------------------------------------------
//
// Assimp parses whatever it is given; some damaged files make it spin forever (an ASCII PLY
// cut inside its header) or trip an assertion that aborts the process (a PLY face with a
// negative index count reaches the triangulation). So a file reaches Assimp only in a format
// chiaro supports, when its content looks like that format, and, for PLY, when its header is
// complete and its declared counts fit the file. What Assimp returns is checked before any
// post-processing step runs on it.

struct MeshFormat {
  const char* extension;
  const char* name;
};
constexpr MeshFormat kMeshFormats[] = {{".obj", "OBJ"},  {".ply", "PLY"},  {".fbx", "FBX"}, {".gltf", "glTF"},
                                       {".glb", "GLB"},  {".stl", "STL"},  {".dae", "DAE"}, {".3ds", "3DS"}};
constexpr const char* kMeshSupported = "chiaro reads OBJ, PLY, FBX, glTF/GLB, STL, DAE and 3DS; see docs/formats.md";

std::string mesh_error(const std::string& path, const std::string& why) {
  return "cannot read mesh '" + path + "': " + why;
}

// The file's first `n` bytes (fewer if it is shorter).
std::string file_head(const std::string& path, std::size_t n) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(mesh_error(path, "cannot open the file"), ErrorKind::Io);
  std::string head(n, '\0');
  in.read(head.data(), std::streamsize(n));
  head.resize(std::size_t(in.gcount()));
  return head;
}

std::string read_whole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(mesh_error(path, "cannot open the file"), ErrorKind::Io);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool is_text(std::string_view head) { return head.find('\0') == std::string_view::npos; }

std::string_view skip_space(std::string_view s) {
  if (s.substr(0, 3) == "\xef\xbb\xbf") s.remove_prefix(3);  // UTF-8 byte order mark
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  return s;
}

std::uint32_t little_u32(std::string_view s, std::size_t at) {
  std::uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(s[at + std::size_t(k)]);
  return v;
}

// --- PLY: the header parsed, the data walked, before Assimp sees the file ----------------------

struct PlyProperty {
  int size = 0;        ///< bytes of a value (binary); of the count for a list
  int item_size = 0;   ///< bytes of a list item; 0 = not a list
  bool count_signed = false;
};
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

int ply_type_size(const std::string& t, bool& is_signed) {
  is_signed = t == "char" || t == "short" || t == "int" || t == "int8" || t == "int16" || t == "int32";
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

// The most indices chiaro accepts in one PLY list (a face's polygon).
constexpr std::int64_t kMaxPlyListCount = 65535;

/// Where the PLY header in `head` ends: `end` where its end_header line starts (the lines
/// before it declare), `data_start` after that line; checks that the header is text.
struct PlySpan {
  std::size_t end, data_start;
};
PlySpan ply_header_span(const std::string& path, const std::string& head) {
  // end_header is a line of its own ("...end_header" inside another line is not the end).
  std::size_t end = std::string::npos, data_start = std::string::npos;
  for (std::size_t at = head.find("\nend_header"); at != std::string::npos; at = head.find("\nend_header", at + 1)) {
    std::size_t after = at + 11;
    if (after < head.size() && head[after] == '\r') ++after;
    if (after < head.size() && head[after] == '\n') {
      end = at + 1;
      data_start = after + 1;
      break;
    }
  }
  if (end == std::string::npos) {
    throw Error(mesh_error(path, "PLY header has no end_header line (the file is cut or not a PLY file)"));
  }
  // The header is text: Assimp's header parser misreads control bytes (a NUL in a comment
  // made it crash on the binary data that followed; found by fuzz_mesh).
  for (std::size_t i = 0; i < end; ++i) {
    const auto c = static_cast<unsigned char>(head[i]);
    if (c < 0x20 && c != '\n' && c != '\r' && c != '\t') {
      throw Error(mesh_error(path, "PLY header has a control byte (0x" + std::string(1, "0123456789abcdef"[c >> 4]) +
                                       std::string(1, "0123456789abcdef"[c & 15]) + ") at byte " + std::to_string(i)));
    }
  }
  return {end, data_start};
}

/// The elements the PLY header declares, and its format (checked: ascii or binary).
std::vector<PlyElement> parse_ply_header(const std::string& path, const std::string& header, std::string& format) {
  std::istringstream lines(header);
  std::string line;
  std::vector<PlyElement> elements;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    const std::string where = "PLY header line " + std::to_string(number) + " ('" + line + "')";
    if (key.empty() || key == "ply" || key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      std::string version;
      words >> format >> version;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") {
        throw Error(mesh_error(path, where + ": unknown format"));
      }
    } else if (key == "element") {
      PlyElement e;
      std::string count;
      words >> e.name >> count;
      if (count.empty() || count.size() > 12 || count.find_first_not_of("0123456789") != std::string::npos) {
        throw Error(mesh_error(path, where + ": the count must be a non-negative integer"));
      }
      e.count = std::stoull(count);
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) throw Error(mesh_error(path, where + ": a property before any element"));
      std::string type;
      words >> type;
      PlyProperty p;
      bool is_signed = false;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type;
        p.size = ply_type_size(count_type, p.count_signed);
        p.item_size = ply_type_size(item_type, is_signed);
        if (p.size == 0 || p.item_size == 0 || count_type == "float" || count_type == "float32" ||
            count_type == "double" || count_type == "float64") {
          throw Error(mesh_error(path, where + ": unknown list types"));
        }
      } else {
        p.size = ply_type_size(type, is_signed);
        if (p.size == 0) throw Error(mesh_error(path, where + ": unknown property type"));
      }
      elements.back().properties.push_back(p);
    }
    // Other lines are skipped, as Assimp does: some exporters write a comment without the
    // "comment" keyword (Blender 2.4: "Created by Blender3D 247 ...").
  }
  if (format.empty()) throw Error(mesh_error(path, "PLY header has no format line"));
  return elements;
}

/// The header declares vertices, and its counts fit the file's data_bytes.
void check_ply_counts(const std::string& path, const std::vector<PlyElement>& elements, const std::string& format,
                      std::uint64_t data_bytes) {
  const bool has_vertices = std::any_of(elements.begin(), elements.end(), [](const PlyElement& e) {
    return e.name == "vertex" && e.count > 0;
  });
  if (!has_vertices) throw Error(mesh_error(path, "PLY header declares no vertices (element vertex N)"));
  // Every record takes at least one byte per value (two in ASCII: a digit and a separator),
  // so the declared counts must fit the file: a header may claim billions of vertices.
  std::uint64_t least = 0;
  for (const PlyElement& e : elements) {
    if (e.count > 0 && e.properties.empty()) {
      throw Error(mesh_error(path, "PLY element '" + e.name + "' has a count but no properties"));
    }
    std::uint64_t record = 0;
    for (const PlyProperty& p : e.properties) record += format == "ascii" ? 2 : std::uint64_t(p.size);
    least += e.count * record;
    if (least > data_bytes + 1) {
      throw Error(mesh_error(path, "PLY element '" + e.name + "' declares " + std::to_string(e.count) +
                                       " records, more than the file holds (" + std::to_string(data_bytes) +
                                       " bytes of data)"));
    }
  }
}

/// Walks the PLY data after data_start: every list count non-negative and at most
/// kMaxPlyListCount, and every declared record present.
void walk_ply_data(const std::string& path, const std::vector<PlyElement>& elements, const std::string& format,
                   std::size_t data_start) {
  const std::string all = read_whole(path);
  std::string_view data(all);
  data.remove_prefix(std::min(data.size(), data_start));
  const bool ascii = format == "ascii", big = format == "binary_big_endian";
  std::size_t at = 0;
  auto fail_short = [&](const PlyElement& e, std::uint64_t i) {
    throw Error(mesh_error(path, "PLY data ends in record " + std::to_string(i) + " of element '" + e.name +
                                     "' (the file is cut)"));
  };
  auto bad_count = [&](const PlyElement& e, std::uint64_t i, const std::string& value) {
    throw Error(mesh_error(path, "PLY element '" + e.name + "' record " + std::to_string(i) + " has list count " +
                                     value + " (must be 0 to " + std::to_string(kMaxPlyListCount) + ")"));
  };
  auto next_token = [&](const PlyElement& e, std::uint64_t i) -> std::string_view {
    while (at < data.size() && std::isspace(static_cast<unsigned char>(data[at]))) ++at;
    if (at >= data.size()) fail_short(e, i);
    const std::size_t from = at;
    while (at < data.size() && !std::isspace(static_cast<unsigned char>(data[at]))) ++at;
    return data.substr(from, at - from);
  };
  for (const PlyElement& e : elements) {
    for (std::uint64_t i = 0; i < e.count; ++i) {
      for (const PlyProperty& p : e.properties) {
        if (ascii) {
          const std::string_view token = next_token(e, i);
          if (p.item_size == 0) continue;
          std::int64_t n = -1;
          const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), n);
          if (ec != std::errc() || ptr != token.data() + token.size() || n < 0 || n > kMaxPlyListCount) {
            bad_count(e, i, std::string(token.substr(0, 20)));
          }
          for (std::int64_t k = 0; k < n; ++k) next_token(e, i);
        } else {
          if (data.size() - at < std::size_t(p.size)) fail_short(e, i);
          if (p.item_size == 0) {
            at += std::size_t(p.size);
            continue;
          }
          std::uint64_t raw = 0;
          for (int k = 0; k < p.size; ++k) {
            const auto byte = static_cast<unsigned char>(data[at + std::size_t(big ? k : p.size - 1 - k)]);
            raw = (raw << 8) | byte;
          }
          at += std::size_t(p.size);
          std::int64_t n = std::int64_t(raw);
          if (p.count_signed && (raw >> (8 * p.size - 1)) != 0) n = std::int64_t(raw) - (std::int64_t(1) << (8 * p.size));
          if (n < 0 || n > kMaxPlyListCount) bad_count(e, i, std::to_string(n));
          const std::size_t bytes = std::size_t(n) * std::size_t(p.item_size);
          if (data.size() - at < bytes) fail_short(e, i);
          at += bytes;
        }
      }
    }
  }
}

void check_ply(const std::string& path, std::uintmax_t file_size) {
  constexpr std::size_t kMaxHeader = 1 << 16;
  const std::string head = file_head(path, kMaxHeader);
  if (head.rfind("ply", 0) != 0 || (head.size() > 3 && head[3] != '\n' && head[3] != '\r')) {
    throw Error(mesh_error(path, "not a PLY file (it does not start with 'ply')"));
  }
  const auto [end, data_start] = ply_header_span(path, head);
  std::string format;
  const std::vector<PlyElement> elements = parse_ply_header(path, head.substr(0, end), format);
  const std::uint64_t data_bytes = file_size > data_start ? file_size - data_start : 0;
  check_ply_counts(path, elements, format, data_bytes);
  walk_ply_data(path, elements, format, data_start);
}

/// An ASCII STL is whole: "solid NAME", facets of "facet normal x y z / outer loop / vertex
/// x y z (3 or more) / endloop / endfacet", and "endsolid [NAME]" after the last facet (one
/// or more solids). Assimp takes a file cut inside a facet, or without its endsolid, for
/// whatever it read so far; a cut file is refused instead, naming the line.
void check_ascii_stl(const std::string& path) {
  const std::string all = read_whole(path);
  enum class In { Outside, Solid, Facet, Loop, LoopDone } state = In::Outside;
  std::size_t at = all.rfind("\xef\xbb\xbf", 0) == 0 ? 3 : 0, line = 1, vertices = 0;  // after a UTF-8 BOM
  bool any_solid = false;
  auto refuse = [&](const std::string& why) {
    throw Error(mesh_error(path, "not a valid ASCII STL file: " + why + " (line " + std::to_string(line) + ")"));
  };
  // The next whitespace-separated word ("" at the end), counting lines.
  auto word = [&]() -> std::string_view {
    while (at < all.size() && std::isspace(static_cast<unsigned char>(all[at]))) line += all[at++] == '\n';
    const std::size_t from = at;
    while (at < all.size() && !std::isspace(static_cast<unsigned char>(all[at]))) ++at;
    return std::string_view(all).substr(from, at - from);
  };
  auto rest_of_line = [&] {  // a solid's name
    while (at < all.size() && all[at] != '\n') ++at;
  };
  auto numbers = [&](const char* what) {
    for (int k = 0; k < 3; ++k) {
      std::string_view w = word();
      if (!w.empty() && w.front() == '+') w.remove_prefix(1);
      float v = 0;
      const auto [ptr, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
      if (w.empty() || ec != std::errc() || ptr != w.data() + w.size()) refuse(std::string(what) + " needs 3 numbers");
    }
  };
  for (std::string_view w = word(); !w.empty(); w = word()) {
    if (w == "solid" && state == In::Outside) {
      rest_of_line();
      state = In::Solid;
      any_solid = true;
    } else if (w == "endsolid" && state == In::Solid) {
      rest_of_line();
      state = In::Outside;
    } else if (w == "facet" && state == In::Solid) {
      if (word() != "normal") refuse("'facet' without 'normal'");
      numbers("'facet normal'");
      state = In::Facet;
    } else if (w == "outer" && state == In::Facet) {
      if (word() != "loop") refuse("'outer' without 'loop'");
      state = In::Loop;
      vertices = 0;
    } else if (w == "vertex" && state == In::Loop) {
      numbers("'vertex'");
      ++vertices;
    } else if (w == "endloop" && state == In::Loop) {
      if (vertices < 3) refuse("a loop of " + std::to_string(vertices) + " vertices");
      state = In::LoopDone;
    } else if (w == "endfacet" && state == In::LoopDone) {
      state = In::Solid;
    } else {
      refuse("unexpected '" + std::string(w.substr(0, 20)) + "'");
    }
  }
  if (!any_solid) refuse("no 'solid'");
  if (state == In::Facet || state == In::Loop || state == In::LoopDone) refuse("the file ends inside a facet (it is cut)");
  if (state == In::Solid) refuse("no 'endsolid' at the end (the file is cut)");
}

// The content must look like the format its extension names (cheap checks of the first bytes).
void check_content(const std::string& path, const std::string& name, std::uintmax_t size) {
  const std::string head = file_head(path, 4096);
  auto refuse = [&](const std::string& why) { throw Error(mesh_error(path, "not a valid " + name + " file: " + why)); };
  if (name == "PLY") {
    check_ply(path, size);
  } else if (name == "OBJ") {
    if (!is_text(head)) refuse("binary data in a text format");
  } else if (name == "FBX") {
    const bool binary = head.rfind(std::string("Kaydara FBX Binary  \0", 21), 0) == 0;
    std::string lower = head;
    for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (!binary && !(is_text(head) && lower.find("fbx") != std::string::npos)) {
      refuse("neither binary FBX ('Kaydara FBX Binary') nor ASCII FBX");
    }
  } else if (name == "glTF") {
    if (!is_text(head) || skip_space(head).substr(0, 1) != "{") refuse("not a JSON object");
  } else if (name == "GLB") {
    if (head.size() < 12 || head.substr(0, 4) != "glTF") refuse("no 'glTF' magic");
    if (little_u32(head, 8) != size) refuse("the header's length is not the file's size");
  } else if (name == "STL") {
    // Binary: an 80-byte header, a triangle count and 50 bytes per triangle. ASCII: "solid".
    const bool binary = head.size() >= 84 && 84 + 50 * std::uintmax_t(little_u32(head, 80)) == size;
    if (!binary && !(is_text(head) && skip_space(head).substr(0, 5) == "solid")) {
      refuse("neither binary STL (its triangle count does not match the size) nor ASCII STL ('solid')");
    }
    if (!binary) check_ascii_stl(path);
  } else if (name == "DAE") {
    if (!is_text(head) || skip_space(head).substr(0, 1) != "<" || head.find("COLLADA") == std::string::npos) {
      refuse("not a COLLADA XML document");
    }
  } else if (name == "3DS") {
    // The main chunk: id 0x4D4D and its length, at most the file's size.
    if (head.size() < 6 || head[0] != '\x4d' || head[1] != '\x4d' || little_u32(head, 2) > size) {
      refuse("no 3DS main chunk");
    }
  }
}

// What Assimp returned, checked before any post-processing step touches it.
void check_scene(const std::string& path, const aiScene* scene) {
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes ? scene->mMeshes[m] : nullptr;
    if (!mesh) throw Error(mesh_error(path, "mesh " + std::to_string(m) + " is missing"));
    if (mesh->mNumVertices > 0 && !mesh->mVertices) throw Error(mesh_error(path, "a mesh has no vertex data"));
    if (mesh->mNumFaces > 0 && !mesh->mFaces) throw Error(mesh_error(path, "a mesh has no face data"));
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices == 0 || !face.mIndices) {
        throw Error(mesh_error(path, "face " + std::to_string(f) + " has no vertex indices"));
      }
      for (unsigned k = 0; k < face.mNumIndices; ++k) {
        if (face.mIndices[k] >= mesh->mNumVertices) {
          throw Error(mesh_error(path, "face " + std::to_string(f) + " refers to vertex " +
                                           std::to_string(face.mIndices[k]) + " of " +
                                           std::to_string(mesh->mNumVertices)));
        }
      }
    }
  }
  // Nodes: mesh references in range, and a bounded depth (append_node recurses).
  std::vector<std::pair<const aiNode*, int>> stack{{scene->mRootNode, 0}};
  while (!stack.empty()) {
    const auto [node, depth] = stack.back();
    stack.pop_back();
    if (!node) throw Error(mesh_error(path, "a node is missing"));
    if (depth > 256) throw Error(mesh_error(path, "nodes nested more than 256 deep"));
    for (unsigned m = 0; m < node->mNumMeshes; ++m) {
      if (node->mMeshes[m] >= scene->mNumMeshes) throw Error(mesh_error(path, "a node refers to a missing mesh"));
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) stack.push_back({node->mChildren[c], depth + 1});
  }
}

}  // namespace

TriangleMesh load_mesh(const std::string& path) {
  std::error_code ec;
  require_regular_file(path, "mesh");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(mesh_error(path, "cannot read the file's size"), ErrorKind::Io);
  if (size == 0) throw Error(mesh_error(path, "file is empty"));
  if (size > kMaxMeshFileBytes) {
    throw Error(mesh_error(path, std::to_string(size) + " bytes, more than the " + std::to_string(kMaxMeshFileBytes) +
                                     " chiaro reads"));
  }
  const std::string ext = lower_extension(path);
  const MeshFormat* format = nullptr;
  for (const MeshFormat& f : kMeshFormats) {
    if (ext == f.extension) format = &f;
  }
  if (!format) {
    throw Error(mesh_error(path, "unsupported mesh format '" + (ext.empty() ? std::string("(no extension)") : ext) +
                                     "' (" + kMeshSupported + ")"));
  }
  check_content(path, format->name, size);

  Assimp::Importer importer;
  importer.SetPropertyFloat(AI_CONFIG_PP_GSN_MAX_SMOOTHING_ANGLE, 60.0f);
  // FBX lengths in metres. Assimp 5.2 records an FBX file's unit (UnitScaleFactor, in
  // centimetres per unit) as the file scale that aiProcess_GlobalScale applies; every other
  // format's file scale is 1. AI_CONFIG_FBX_CONVERT_TO_M is set too for Assimp versions that
  // read it; 5.2 does not (a test pins the result, so a change shows).
  importer.SetPropertyBool(AI_CONFIG_FBX_CONVERT_TO_M, true);
  // No post-processing while reading: the steps run on a scene checked first.
  const aiScene* scene = nullptr;
  try {
    scene = importer.ReadFile(path, 0);
    if (scene && scene->mRootNode && !(scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
      check_scene(path, scene);
      scene = importer.ApplyPostProcessing(aiProcess_ValidateDataStructure);
      if (scene) {
        scene = importer.ApplyPostProcessing(aiProcess_GlobalScale | aiProcess_Triangulate |
                                             aiProcess_GenSmoothNormals | aiProcess_JoinIdenticalVertices |
                                             aiProcess_SortByPType);
      }
    }
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw Error(mesh_error(path, "out of memory while reading it"));
  } catch (const std::exception& e) {
    throw Error(mesh_error(path, one_line(e.what())));
  }
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    const std::string why = one_line(importer.GetErrorString());
    throw Error(mesh_error(path, why.empty() ? "not a mesh file" : why));
  }
  TriangleMesh mesh;
  bool all_uvs = true;
  append_node(scene, scene->mRootNode, aiMatrix4x4(), mesh, all_uvs);
  if (!all_uvs) mesh.uvs.clear();
  if (mesh.triangles.empty()) throw Error("mesh '" + path + "' has no triangles");
  for (const Vec3& v : mesh.vertices) {
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
      throw Error("mesh '" + path + "' has non-finite vertex coordinates");
    }
  }
  if (!(mesh.area() > 0.0)) throw Error("mesh '" + path + "' has zero surface area");
  return mesh;
}

}  // namespace chiaro
