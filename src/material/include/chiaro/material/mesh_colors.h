// chiaro — per-face barycentric samples on a triangle mesh ("Mesh Colors", Yuksel, Keyser
// & House 2010), holding the brightness s of the interpolative material (docs/algorithms.md §5).
//
// Layout. Face f has a resolution R_f ≥ 1 (a power of two). Its sample grid is the
// barycentric lattice (i/R_f, j/R_f, k/R_f), i + j + k = R_f, with (i, j, k) the weights
// of the triangle's corners 0, 1, 2. The lattice points are stored once on the mesh:
// - vertex samples (i, j or k = R_f): one per *welded* vertex, shared by all its faces;
// - edge samples (one coordinate 0, the others > 0): R_e − 1 per edge, shared by the
//   faces of the edge, ordered from the edge's lower welded vertex id to the higher;
// - interior samples (all coordinates > 0): (R_f − 1)(R_f − 2)/2, private to the face.
// Sample ids: vertex samples first (welded vertex order), then edge samples edge by edge
// (edges in order of first appearance over the faces' edges 01, 12, 20), then interior
// samples face by face (k = 1..R−2 outer, j = 1..R−1−k inner).
//
// Welding. Vertices are welded by exact position (-0 equals +0) before the topology is
// built, so the duplicated vertices Assimp keeps at UV seams share samples: a UV seam is
// no seam in s. Vertices no triangle uses get no sample.
//
// Resolution rule. For a spacing h, R_f is the smallest power of two with
// longest_edge(f) / R_f ≤ h. An edge's resolution R_e is the *smallest* R_f of its faces:
// then R_e divides the R_f of every face of the edge (powers of two), and |e| / R_e ≤ h
// still holds, since e is an edge of the face that gave R_e. A face whose R_f exceeds an
// edge's R_e reads its lattice points on that edge from the edge's piecewise-linear
// function g_e (linear between the edge's knots); because the edge's knots are a subset
// of the face's lattice points, the face's linear filter reproduces g_e exactly along
// the edge, and s is continuous across every edge and vertex.
//
// Lookup. `lookup(face, b)` with barycentrics b (weights of corners 0, 1, 2; negatives are
// clamped to 0, then b is normalised): Linear filters the face's lattice linearly inside
// its triangular cell; Nearest takes the lattice point of largest weight in that cell. A
// query exactly on an edge (a zero weight) evaluates g_e from the canonical edge parameter
// t = b_hi / (b_lo + b_hi) (lo/hi: the edge's welded vertex ids), and a query on a vertex
// returns the vertex sample; so the faces of an edge return bit-identical values on it
// for any resolutions. Embree's hit (u, v) is b = (1 − u − v, u, v): see lookup_uv.
//
// Positions and normals (from_resolutions_placed: those of the placed mesh, the layout
// still from the object-space one). Each sample has a world position (on its face, edge or vertex)
// and a unit normal: Smooth (default) interpolates angle-weighted vertex normals across
// edges and faces; Flat gives interior samples the face normal and shared samples the
// normalised sum of their faces' unit normals. Degenerate geometry can give a zero normal.
//
// Thread safety: const members are safe from any number of threads; values may be
// written concurrently for distinct samples.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "chiaro/core/mesh.h"
#include "chiaro/material/sample_index.h"

namespace chiaro {

/// What a brightness file records about its mesh: counts and FNV-1a 64 of the vertex
/// positions (float32 x, y, z each, little-endian) followed by the triangle indices
/// (uint32 each). UVs are not part of it.
struct MeshFingerprint {
  std::uint64_t vertices = 0;
  std::uint64_t triangles = 0;
  std::uint64_t hash = 0;
  bool operator==(const MeshFingerprint&) const = default;
  std::string str() const;  ///< "V vertices, T triangles, fnv1a64:…"
};

MeshFingerprint mesh_fingerprint(const TriangleMesh& mesh);

enum class SampleFilter { Linear, Nearest };
enum class SampleNormals { Smooth, Flat };

struct MeshColorsOptions {
  SampleNormals normals = SampleNormals::Smooth;
  /// Building throws chiaro::Error when the samples would exceed this (memory: about
  /// 44 bytes per sample for values, positions, normals and the brush grid, plus the
  /// grid's cell table, at most 16 more).
  std::uint64_t max_samples = 50'000'000;
};

class MeshColors {
 public:
  MeshColors() = default;

  /// Resolutions from the spacing rule (file comment) for `max_spacing` h > 0 in world
  /// units. Throws chiaro::Error for h ≤ 0 or non-finite, for a mesh without triangles,
  /// an index out of range, or when the sample count would exceed options.max_samples
  /// (the message names the spacing and the count).
  static MeshColors from_spacing(const TriangleMesh& mesh, float max_spacing, const MeshColorsOptions& options = {});

  /// The per-face resolutions from_spacing would build (same checks and errors), without
  /// building the samples: for a layout taken from one mesh (object space) and built on
  /// another with the same triangles (the mesh placed in the scene).
  static std::vector<std::uint32_t> spacing_resolutions(const TriangleMesh& mesh, float max_spacing);

  /// Given per-face resolutions (one per triangle, each a power of two in [1, 32768]),
  /// e.g. from a brightness file. Throws chiaro::Error as from_spacing.
  static MeshColors from_resolutions(const TriangleMesh& mesh, const std::vector<std::uint32_t>& resolutions,
                                     const MeshColorsOptions& options = {});

  /// The same layout as from_resolutions(object_mesh, ...) — welding, edges and sample ids
  /// from `object_mesh` — with the sample positions and normals of `placed_mesh`, the same
  /// mesh moved into the world (same vertex count and triangles; any transform). So the
  /// layout does not depend on where the object is placed. fingerprint() is the object
  /// mesh's. Throws chiaro::Error as from_resolutions, or when the meshes do not match.
  static MeshColors from_resolutions_placed(const TriangleMesh& object_mesh, const TriangleMesh& placed_mesh,
                                            const std::vector<std::uint32_t>& resolutions,
                                            const MeshColorsOptions& options = {});

  /// The resolution the spacing rule gives a face whose longest edge is `longest_edge`.
  static std::uint32_t resolution_for(double longest_edge, double max_spacing);

  std::size_t sample_count() const { return values_.size(); }
  std::size_t face_count() const { return res_.size(); }
  std::size_t edge_count() const { return edge_res_.size(); }
  /// Welded vertices = vertex samples (ids [0, vertex_sample_count())).
  std::size_t vertex_sample_count() const { return vertex_count_; }

  std::uint32_t face_resolution(std::size_t face) const { return res_[face]; }
  const std::vector<std::uint32_t>& face_resolutions() const { return res_; }
  std::uint32_t edge_resolution(std::size_t edge) const { return edge_res_[edge]; }
  /// Edge id of a face's local edge (0: corners 0–1, 1: corners 1–2, 2: corners 2–0).
  std::uint32_t face_edge(std::size_t face, int local_edge) const { return face_edge_[face][local_edge]; }
  /// Welded vertex id (= vertex sample id) of a face's corner.
  std::uint32_t face_vertex(std::size_t face, int corner) const { return face_vert_[face][corner]; }
  /// Largest sample spacing: max over faces of longest edge / R_f (≤ the h built with).
  double max_face_spacing() const { return max_face_spacing_; }

  /// Sample id of a face's lattice point (j, k) (i = R_f − j − k), or −1 where the point
  /// lies on an edge between the edge's knots (its value is then interpolated).
  std::int64_t lattice_sample(std::size_t face, std::uint32_t j, std::uint32_t k) const;

  const std::vector<Vec3>& positions() const { return positions_; }
  const std::vector<Vec3>& normals() const { return normals_; }
  const std::vector<float>& values() const { return values_; }
  std::vector<float>& values() { return values_; }
  float value(std::size_t sample) const { return values_[sample]; }
  void set_value(std::size_t sample, float v) { values_[sample] = v; }
  /// Replaces all values; throws chiaro::Error if the size differs from sample_count().
  void set_values(std::vector<float> v);

  /// s at barycentrics b on `face` (file comment). Values are 0 until set.
  float lookup(std::size_t face, const Vec3& b, SampleFilter filter = SampleFilter::Linear) const;
  float lookup_uv(std::size_t face, float u, float v, SampleFilter filter = SampleFilter::Linear) const {
    return lookup(face, {1.0f - u - v, u, v}, filter);
  }

  /// The grid over the sample positions (for brushes).
  const SampleIndex& index() const { return index_; }
  const MeshFingerprint& fingerprint() const { return fingerprint_; }

 private:
  /// Validates the resolutions for `mesh` (throws); returns an empty MeshColors.
  static MeshColors from_resolutions_checked(const TriangleMesh& mesh, const std::vector<std::uint32_t>& resolutions);
  /// Welds and builds the topology from `mesh`, the positions from `placed` (null: mesh).
  void build(const TriangleMesh& mesh, std::vector<std::uint32_t> res, const MeshColorsOptions& options,
             const std::string& cause, const TriangleMesh* placed = nullptr);
  float knot_value(std::uint32_t edge, std::uint32_t m) const;
  float edge_value(std::uint32_t edge, double t, bool nearest) const;
  float grid_value(std::size_t face, std::uint32_t j, std::uint32_t k) const;

  std::size_t vertex_count_ = 0;
  std::vector<std::uint32_t> res_;                       ///< per face
  std::vector<std::uint32_t> interior_offset_;           ///< per face: first interior sample
  std::vector<std::array<std::uint32_t, 3>> face_vert_;  ///< welded corner ids
  std::vector<std::array<std::uint32_t, 3>> face_edge_;  ///< edge ids of local edges 01, 12, 20
  std::vector<std::uint8_t> face_flip_;                  ///< bit e: local edge e runs hi → lo
  std::vector<std::array<std::uint32_t, 2>> edge_vert_;  ///< (lo, hi) welded ids
  std::vector<std::uint32_t> edge_res_;
  std::vector<std::uint32_t> edge_offset_;               ///< first sample of knot 1
  std::vector<Vec3> positions_, normals_;
  std::vector<float> values_;
  double max_face_spacing_ = 0.0;
  SampleIndex index_;
  MeshFingerprint fingerprint_;
};

}  // namespace chiaro
