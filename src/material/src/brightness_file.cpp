#include "chiaro/material/brightness_file.h"

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string_view>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "chiaro/core/hash.h"

namespace chiaro {

static_assert(std::endian::native == std::endian::little, "the .cbrt writer assumes a little-endian host");

namespace {

constexpr char kMagic[8] = {'C', 'H', 'I', 'B', 'R', 'T', '\r', '\n'};
constexpr std::uint32_t kFloat32 = 1;
constexpr std::size_t kHeaderV1 = 48;
constexpr std::size_t kHeaderV2 = 56;

template <class T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <class T>
T get(const std::string& in, std::size_t at) {
  T v;
  std::memcpy(&v, in.data() + at, sizeof v);
  return v;
}

}  // namespace

void save_brightness(const std::string& path, const MeshColors& samples, const MeshFingerprint& object_mesh,
                     double spacing) {
  if (!(spacing >= 0.0) || !std::isfinite(spacing)) {
    throw Error("brightness file '" + path + "': the spacing must be >= 0, got " + std::to_string(spacing));
  }
  const std::vector<std::uint32_t>& res = samples.face_resolutions();
  const std::vector<float>& values = samples.values();
  if (res.size() != object_mesh.triangles) {
    throw Error("brightness file '" + path + "': the samples have " + std::to_string(res.size()) +
                " faces, the mesh named has " + std::to_string(object_mesh.triangles) + " triangles");
  }
  std::string out;
  out.reserve(kHeaderV2 + 4 * res.size() + 4 * values.size() + 8);
  out.append(kMagic, 8);
  put(out, kBrightnessFileVersion);
  put(out, kFloat32);
  put(out, object_mesh.vertices);
  put(out, object_mesh.triangles);
  put(out, object_mesh.hash);
  put(out, std::uint64_t(values.size()));
  put(out, spacing);
  out.append(reinterpret_cast<const char*>(res.data()), res.size() * sizeof(std::uint32_t));
  out.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
  put(out, fnv1a64(out));
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (f) f.write(out.data(), std::streamsize(out.size()));
    if (f) f.close();
    if (!f) throw Error("cannot write '" + path + "': " + std::strerror(errno), ErrorKind::Io);
  });
}

void save_brightness(const std::string& path, const MeshColors& samples) {
  save_brightness(path, samples, samples.fingerprint(), 0.0);
}

MeshColors load_brightness(const std::string& path, const TriangleMesh& mesh, const MeshColorsOptions& options) {
  return load_brightness(path, mesh, mesh, options);
}

MeshColors load_brightness(const std::string& path, const TriangleMesh& object_mesh, const TriangleMesh& placed_mesh,
                           const MeshColorsOptions& options) {
  const std::string in = read_text_file(path);
  const std::string where = "brightness file '" + path + "'";
  if (in.size() < 8 || std::memcmp(in.data(), kMagic, 8) != 0) {
    throw Error(where + " is not a chiaro brightness file (bad magic)");
  }
  if (in.size() < kHeaderV1 + 8) throw Error(where + " is truncated (" + std::to_string(in.size()) + " bytes)");
  const auto version = get<std::uint32_t>(in, 8);
  if (version != 1 && version != 2) {
    throw Error(where + " has version " + std::to_string(version) + "; this chiaro reads versions 1 and 2");
  }
  const std::size_t header = version == 1 ? kHeaderV1 : kHeaderV2;
  if (in.size() < header + 8) throw Error(where + " is truncated (" + std::to_string(in.size()) + " bytes)");
  const auto encoding = get<std::uint32_t>(in, 12);
  if (encoding != kFloat32) throw Error(where + " has unknown sample encoding " + std::to_string(encoding));
  MeshFingerprint fp;
  fp.vertices = get<std::uint64_t>(in, 16);
  fp.triangles = get<std::uint64_t>(in, 24);
  fp.hash = get<std::uint64_t>(in, 32);
  const auto n = get<std::uint64_t>(in, 40);
  // Sizes in 64 bit; absurd counts cannot overflow (each is < 2^62 before the multiply).
  if (fp.triangles > (std::uint64_t(1) << 40) || n > (std::uint64_t(1) << 40)) {
    throw Error(where + " is corrupted (impossible counts in the header)");
  }
  const std::uint64_t expected = header + 4 * fp.triangles + 4 * n + 8;
  if (in.size() < expected) {
    throw Error(where + " is truncated (" + std::to_string(in.size()) + " bytes, the header announces " +
                std::to_string(expected) + ")");
  }
  if (in.size() > expected) {
    throw Error(where + " has " + std::to_string(in.size() - expected) + " unexpected bytes after its data");
  }
  const auto stored = get<std::uint64_t>(in, std::size_t(expected - 8));
  if (fnv1a64(std::string_view(in.data(), std::size_t(expected - 8))) != stored) {
    throw Error(where + " is corrupted (checksum mismatch)");
  }
  if (version == 2) {
    const auto spacing = get<double>(in, 48);
    if (!(spacing >= 0.0) || !std::isfinite(spacing)) throw Error(where + " is corrupted (bad spacing field)");
  }
  if (object_mesh.triangles != placed_mesh.triangles || object_mesh.vertices.size() != placed_mesh.vertices.size()) {
    throw Error(where + ": the placed mesh is not the object's mesh (different counts or triangles)");
  }
  // Version 1 named the mesh as placed in the scene (world space); version 2 the object's own.
  const TriangleMesh& named = version == 1 ? placed_mesh : object_mesh;
  const MeshFingerprint actual = mesh_fingerprint(named);
  if (!(actual == fp)) {
    throw Error(where + " was painted on a different mesh (file: " + fp.str() + "; this mesh" +
                (version == 1 ? std::string(" as placed, which a version 1 file names") : std::string()) + ": " +
                actual.str() + ")");
  }
  std::vector<std::uint32_t> res(static_cast<std::size_t>(fp.triangles));
  std::memcpy(res.data(), in.data() + header, res.size() * 4);
  MeshColors mc;
  try {
    mc = MeshColors::from_resolutions_placed(object_mesh, placed_mesh, res, options);
    // Version 1 welded the placed mesh; where that welds differently (vertices that only
    // coincide once placed), its layout is the placed mesh's own.
    if (version == 1 && mc.sample_count() != n && &object_mesh != &placed_mesh) {
      mc = MeshColors::from_resolutions(placed_mesh, res, options);
    }
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  if (mc.sample_count() != n) {
    throw Error(where + " holds " + std::to_string(n) + " samples; its resolutions give " +
                std::to_string(mc.sample_count()) + " on this mesh");
  }
  std::vector<float> values(static_cast<std::size_t>(n));
  std::memcpy(values.data(), in.data() + header + 4 * fp.triangles, values.size() * 4);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!(values[i] >= 0.0f && values[i] <= 1.0f)) {
      throw Error(where + ": sample " + std::to_string(i) + " is outside [0,1]");
    }
  }
  mc.set_values(std::move(values));
  return mc;
}

}  // namespace chiaro
