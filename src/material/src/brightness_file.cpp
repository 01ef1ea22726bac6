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
constexpr std::uint32_t kVersion = 1;
constexpr std::uint32_t kFloat32 = 1;
constexpr std::size_t kHeader = 48;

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

void save_brightness(const std::string& path, const MeshColors& samples) {
  const std::vector<std::uint32_t>& res = samples.face_resolutions();
  const std::vector<float>& values = samples.values();
  std::string out;
  out.reserve(kHeader + 4 * res.size() + 4 * values.size() + 8);
  out.append(kMagic, 8);
  put(out, kVersion);
  put(out, kFloat32);
  put(out, samples.fingerprint().vertices);
  put(out, samples.fingerprint().triangles);
  put(out, samples.fingerprint().hash);
  put(out, std::uint64_t(values.size()));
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

MeshColors load_brightness(const std::string& path, const TriangleMesh& mesh, const MeshColorsOptions& options) {
  const std::string in = read_text_file(path);
  const std::string where = "brightness file '" + path + "'";
  if (in.size() < 8 || std::memcmp(in.data(), kMagic, 8) != 0) {
    throw Error(where + " is not a chiaro brightness file (bad magic)");
  }
  if (in.size() < kHeader + 8) throw Error(where + " is truncated (" + std::to_string(in.size()) + " bytes)");
  const auto version = get<std::uint32_t>(in, 8);
  if (version != kVersion) {
    throw Error(where + " has version " + std::to_string(version) + "; this chiaro reads version " +
                std::to_string(kVersion));
  }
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
  const std::uint64_t expected = kHeader + 4 * fp.triangles + 4 * n + 8;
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
  const MeshFingerprint actual = mesh_fingerprint(mesh);
  if (!(actual == fp)) {
    throw Error(where + " was painted on a different mesh (file: " + fp.str() + "; this mesh: " + actual.str() + ")");
  }
  std::vector<std::uint32_t> res(static_cast<std::size_t>(fp.triangles));
  std::memcpy(res.data(), in.data() + kHeader, res.size() * 4);
  MeshColors mc;
  try {
    mc = MeshColors::from_resolutions(mesh, res, options);
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  if (mc.sample_count() != n) {
    throw Error(where + " holds " + std::to_string(n) + " samples; its resolutions give " +
                std::to_string(mc.sample_count()) + " on this mesh");
  }
  std::vector<float> values(static_cast<std::size_t>(n));
  std::memcpy(values.data(), in.data() + kHeader + 4 * fp.triangles, values.size() * 4);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!(values[i] >= 0.0f && values[i] <= 1.0f)) {
      throw Error(where + ": sample " + std::to_string(i) + " is outside [0,1]");
    }
  }
  mc.set_values(std::move(values));
  return mc;
}

}  // namespace chiaro
