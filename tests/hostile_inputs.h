// Damaged and hostile input files for the reader tests, made by the tests themselves: huge
// declared image sizes, truncated images, PLY files cut in the header or with bad counts,
// flat leaf cards, an FBX file in centimetres.
#pragma once

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "chiaro/core/image.h"
#include "helpers.h"

namespace chiaro::test {

/// Noise (incompressible, so a JPEG or PNG of it has plenty of data to cut).
inline Image noise_image(int w, int h, int c) {
  Image im(w, h, c);
  std::uint32_t s = 12345u;
  for (float& v : im.pixels) {
    s = s * 1664525u + 1013904223u;
    v = float((s >> 24) & 0xffu) / 255.0f;
  }
  return im;
}

/// The first `fraction` of a file's bytes, written to `to`.
inline void write_truncated(const std::string& from, const std::string& to, double fraction) {
  const std::string bytes = read_file(from);
  write_file(to, bytes.substr(0, std::size_t(double(bytes.size()) * fraction)));
}

inline std::uint32_t crc32(const std::string& bytes) {
  std::uint32_t crc = 0xffffffffu;
  for (unsigned char b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

inline std::string big_endian(std::uint32_t v) {
  return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

/// A valid small PNG whose header (IHDR, with a correct CRC) declares `w` x `h` pixels.
inline void write_png_declaring(const std::string& path, std::uint32_t w, std::uint32_t h) {
  write_image(path, noise_image(4, 4, 3));
  std::string png = read_file(path);
  // Signature (8), IHDR length (4), "IHDR" (4), width (4), height (4), 5 bytes, CRC (4).
  std::string ihdr = "IHDR" + big_endian(w) + big_endian(h) + png.substr(24, 5);
  png.replace(12, 17, ihdr);
  png.replace(29, 4, big_endian(crc32(ihdr)));
  write_file(path, png);
}

/// A valid small JPEG whose frame header (SOF0) declares `w` x `h` pixels.
inline void write_jpeg_declaring(const std::string& path, std::uint16_t w, std::uint16_t h) {
  write_image(path, noise_image(16, 16, 3));
  std::string jpg = read_file(path);
  const std::size_t sof = jpg.find("\xff\xc0");
  if (sof == std::string::npos) return;
  // Marker (2), length (2), precision (1), height (2), width (2).
  jpg[sof + 5] = char(h >> 8);
  jpg[sof + 6] = char(h & 0xff);
  jpg[sof + 7] = char(w >> 8);
  jpg[sof + 8] = char(w & 0xff);
  write_file(path, jpg);
}

/// A complete ASCII PLY triangle (the header's text first, then the data).
inline const char* kPlyHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
inline std::string ply_triangle(const std::string& face = "3 0 1 2\n") {
  return std::string(kPlyHeader) + "0 0 0\n1 0 0\n0 1 0\n" + face;
}

/// A binary little-endian PLY triangle whose face's index count (an int) is `count`.
inline std::string binary_ply_with_count(std::int32_t count) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n";
  auto put32 = [&](std::uint32_t v) {
    for (int k = 0; k < 4; ++k) s.push_back(char((v >> (8 * k)) & 0xff));
  };
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  for (float f : xyz) {
    std::uint32_t bits;
    std::memcpy(&bits, &f, 4);
    put32(bits);
  }
  put32(std::uint32_t(count));
  for (std::uint32_t i = 0; i < 3; ++i) put32(i);
  return s;
}

/// An OBJ polygon in a plane: `outline` as (u, v) pairs, placed as (u, v, 0) in the XY
/// plane, (u, 0, v) in XZ or (0, u, v) in YZ; one face (Assimp triangulates it as a fan).
inline std::string planar_obj(const std::vector<std::pair<double, double>>& outline, char plane) {
  std::string s;
  for (const auto& [u, v] : outline) {
    const std::string su = std::to_string(u), sv = std::to_string(v);
    if (plane == 'z') s += "v " + su + " " + sv + " 0\n";
    if (plane == 'y') s += "v " + su + " 0 " + sv + "\n";
    if (plane == 'x') s += "v 0 " + su + " " + sv + "\n";
  }
  s += "f";
  for (std::size_t i = 1; i <= outline.size(); ++i) s += " " + std::to_string(i);
  return s + "\n";
}

/// A minimal ASCII FBX 7.4 file: one quad card of `w` x `h` file units, and the file's
/// unit as UnitScaleFactor (FBX's meaning: centimetres per file unit; 1 = centimetres, as
/// 3D tools export by default; 100 = metres).
inline std::string fbx_card(double w, double h, double unit_scale_factor) {
  const std::string sw = std::to_string(w), sh = std::to_string(h);
  return "; FBX 7.4.0 project file\n"
         "FBXHeaderExtension:  {\n\tFBXHeaderVersion: 1003\n\tFBXVersion: 7400\n}\n"
         "GlobalSettings:  {\n\tVersion: 1000\n\tProperties70:  {\n"
         "\t\tP: \"UnitScaleFactor\", \"double\", \"Number\", \"\"," +
         std::to_string(unit_scale_factor) +
         "\n\t}\n}\n"
         "Objects:  {\n"
         "\tGeometry: 100, \"Geometry::card\", \"Mesh\" {\n"
         "\t\tVertices: *12 {\n\t\t\ta: 0,0,0," +
         sw + ",0,0," + sw + "," + sh + ",0,0," + sh +
         ",0\n\t\t}\n"
         "\t\tPolygonVertexIndex: *4 {\n\t\t\ta: 0,1,2,-4\n\t\t}\n\t}\n"
         "\tModel: 200, \"Model::card\", \"Mesh\" {\n\t\tVersion: 232\n\t}\n}\n"
         "Connections:  {\n\tC: \"OO\",100,200\n\tC: \"OO\",200,0\n}\n";
}

/// Runs `chiaro args` for at most `seconds`; a run still going then is killed and reported
/// as exit code -2 (a hang fails the test instead of stopping the suite).
inline RunResult run_chiaro_bounded(const std::vector<std::string>& args, double seconds = 30.0) {
  TempDir io;
  const pid_t pid = spawn_chiaro(args, io);
  RunResult r;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) {
      r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.exit_code = -2;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r.out = read_file(io.file("spawn.stdout"));
  r.err = read_file(io.file("spawn.stderr"));
  return r;
}

}  // namespace chiaro::test
