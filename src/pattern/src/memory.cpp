#include "chiaro/pattern/memory.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>

#include "chiaro/core/error.h"
#include "chiaro/core/rng.h"
#include "chiaro/core/thread_pool.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/optimizer.h"

namespace chiaro {

namespace {

// The optimiser's constants (src/pattern/src/optimizer.cpp): its 16-px tiles and the soft
// objective's 8-px tiles.
constexpr std::uint64_t kTile = 16, kSoftTile = 8;
// Bytes of one TileSet a tile: its flag and its list entry.
constexpr std::uint64_t kTileSetBytes = 1 + 4;
// malloc's bookkeeping per block (glibc, 64-bit).
constexpr std::uint64_t kMallocOverhead = 16;
// A part of a candidate (optimizer.cpp Candidate::Part: delta, tile and change ranges).
constexpr std::uint64_t kPartBytes = 24;
// An entry of merge_parts' list of improving parts.
constexpr std::uint64_t kMergeEntryBytes = 16;
// The pattern file of one instance: its JSON object (7 to 10 members in nlohmann's
// std::map) and its text (about 200 bytes with dump(1)'s indentation).
constexpr std::uint64_t kPatternFileBytesPerInstance = 1100;
// The instances sampled for the spans per instance.
constexpr int kSpanSamples = 64;

std::uint64_t ceil_div(std::uint64_t a, std::uint64_t b) { return (a + b - 1) / b; }

/// std::vector's capacity after n push_backs from empty (libstdc++ doubles from 1).
std::uint64_t grown_capacity(std::uint64_t n) {
  std::uint64_t c = n ? 1 : 0;
  while (c < n) c *= 2;
  return c;
}

int resolved_threads(int threads) {
  return threads > 0 ? threads : std::min(ThreadPool::hardware_threads(), ThreadPool::kMaxThreads);
}

/// The lattice's cell side in pixels (PatternParams::cell_pixels, as the optimiser takes it).
int lattice_cell_pixels(const PatternParams& params, int width) { return params.cell_pixels(width); }

/// The mean recorded spans, and the mean bytes of their vectors (as std::vector grows them,
/// malloc's bookkeeping included), of a fixed sample of instances drawn as the optimiser
/// draws new ones, centred on the plane.
std::pair<double, double> sample_spans(int width, int height, const PatternParams& params,
                                       const std::vector<ElementalShape>& shapes) {
  const PlaneFrame frame{width, height, params.shape_size, false};
  Rng rng(0x6d656d6f7279ull);  // fixed: the estimate is a function of its arguments
  InstanceCoverage cov;
  std::vector<float> scratch;
  double spans = 0, bytes = 0;
  for (int i = 0; i < kSpanSamples; ++i) {
    ShapeInstance s;
    s.shape = std::uint32_t(std::size_t(i) % shapes.size());
    s.x = s.y = 0.5;
    s.rot_z = rng.uniform(-180.0, 180.0);
    s.rot_x = rng.uniform(-params.tilt_max, params.tilt_max);
    s.rot_y = rng.uniform(-params.tilt_max, params.tilt_max);
    s.scale = rng.uniform(params.scale_min, params.scale_max);
    InstanceCoverage fresh;
    record_coverage(shapes[s.shape], s, frame, fresh, scratch);
    const std::uint64_t capacity = grown_capacity(fresh.spans.size());
    spans += double(fresh.spans.size());
    bytes += double(capacity * sizeof(Span) + (capacity ? kMallocOverhead : 0));
  }
  return {spans / kSpanSamples, bytes / kSpanSamples};
}

}  // namespace

PatternMemoryEstimate estimate_pattern_memory(int width, int height, const PatternParams& params, int threads,
                                              const std::vector<ElementalShape>& shapes, std::uint64_t given_instances,
                                              bool region, int soft_layers, bool weight) {
  if (width < 1 || height < 1 || width > PatternParams::kMaxSize || height > PatternParams::kMaxSize) {
    throw Error("pattern: the size " + std::to_string(width) + "x" + std::to_string(height) + " is out of range [1, " +
                std::to_string(PatternParams::kMaxSize) + "] a side");
  }
  const std::vector<ElementalShape> leaf = shapes.empty() ? std::vector<ElementalShape>{builtin_leaf()}
                                                          : std::vector<ElementalShape>{};
  const std::vector<ElementalShape>& used = shapes.empty() ? leaf : shapes;
  const std::uint64_t t = std::uint64_t(resolved_threads(threads));
  const std::uint64_t k = std::uint64_t(std::max(1, params.candidates));
  const std::uint64_t w = std::uint64_t(width), h = std::uint64_t(height);
  const std::uint64_t n = w * h, sat = (w + 1) * (h + 1);
  const bool soft = params.objective == "soft";
  const bool merge = params.merge;
  const std::uint64_t layers = soft ? std::uint64_t(soft_layers > 0 ? std::min(soft_layers, 4) : 4) : 0;

  PatternMemoryEstimate e;
  // --- frame ---
  std::uint64_t frame = n * 2 /* guide_q_ */ + n * 4 /* loc_shadow_ */ + n * 2 /* counts_ */ + t * n * 2;
  if (!soft) frame += n * 2;           // loc_cover_
  if (!soft && merge) frame += n * 4;  // loc_err_
  if (soft) {
    frame += (1 + t) * layers * n * (2 + 4);  // counts and blur, the reference's and each thread's
    frame += n * 2 + n * 4 + n * 8;           // soft_shadow_, loc_soft_, guide48_
  }
  if (region) frame += n * 1 + sat * 4;  // region_, outside_prefix_
  if (weight) frame += n * (1 + 2 + 4);  // weight_q_, loc_weight_, and the map as read (a float a pixel)
  const std::uint64_t tiles = ceil_div(w, kTile) * ceil_div(h, kTile);
  frame += tiles * (4 /* tile_cost_ */ + 2 * kTileSetBytes /* tiles_, pending_ */ + 1 /* taken_tiles_ */ +
                    4 /* pending_sat_ */);
  frame += t * tiles * (2 * kTileSetBytes + 4);  // each worker's dirty and change sets, owner
  frame += (k + 1) * tiles * 4;                  // each candidate's part_tiles (at most every tile)
  if (soft) {
    const std::uint64_t soft_tiles = ceil_div(w, kSoftTile) * ceil_div(h, kSoftTile);
    frame += soft_tiles * (8 + 1);
    frame += t * soft_tiles * ((2 * layers + 3) * kTileSetBytes + 4);
    frame += (k + 1) * soft_tiles * 4;
  }
  const std::uint64_t cell = std::uint64_t(lattice_cell_pixels(params, width));
  const std::uint64_t lattice = ceil_div(w, cell) * ceil_div(h, cell);
  frame += lattice * (sizeof(EvaluationCell) + sizeof(double));
  e.frame = frame;

  // --- instances ---
  const std::uint64_t count = given_instances + std::uint64_t(params.initial_instances) + lattice;
  e.instance_count = count;
  const auto [spans, span_bytes] = sample_spans(width, height, params, used);
  e.spans_per_instance = spans;
  std::uint64_t per_instance = sizeof(ShapeInstance) + sizeof(InstanceCoverage) + std::uint64_t(span_bytes) +
                               sizeof(double) /* instance_g_ */ + 1 /* taken_instances_ */ +
                               1 /* instance_stale_ */;
  if (!soft && merge) per_instance += sizeof(double);  // instance_err_
  if (region) per_instance += 1;                       // frozen_
  per_instance += sizeof(ShapeInstance) + sizeof(InstanceCoverage) + sizeof(double) + 1;  // accept()'s next reference and g beside it
  if (!soft && merge) per_instance += sizeof(double);                                      // and its error
  e.instances = count * per_instance;

  // --- candidates ---
  // Each of the K candidates and the merged one: at most one creation per lattice cell, and
  // modifications of a share of the reference (perturbed or adjusted).
  const double modified_share = std::min(1.0, params.perturb_fraction + params.adjust_fraction);
  const auto modified = std::uint64_t(double(count) * modified_share);
  const std::uint64_t changes = lattice + modified;
  const std::uint64_t per_candidate = lattice * sizeof(ShapeInstance) +
                                      modified * sizeof(std::pair<std::uint32_t, ShapeInstance>) +
                                      (merge ? changes * (kPartBytes + 4 /* part_changes */) : 0);
  e.candidates = (k + 1) * per_candidate;
  if (merge) {
    e.candidates += t * changes * (4 + 4);       // each worker's union-find parent and part_of
    e.candidates += k * changes * kMergeEntryBytes;  // merge_parts' improving parts
  }

  // --- host ---
  e.host = std::max(n * (4 + 2), count * kPatternFileBytesPerInstance);
  return e;
}

std::uint64_t available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string line;
  while (std::getline(meminfo, line)) {
    if (line.rfind("MemAvailable:", 0) == 0) {
      std::istringstream in(line.substr(13));
      std::uint64_t kib = 0;
      if (in >> kib) return kib * 1024;
    }
  }
#if defined(_SC_AVPHYS_PAGES) && defined(_SC_PAGESIZE)
  const long pages = ::sysconf(_SC_AVPHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) return std::uint64_t(pages) * std::uint64_t(page);
#endif
  return 0;
}

std::string memory_text(double bytes) {
  char buf[48];
  const double gb = bytes / double(1ull << 30);
  if (gb >= 0.1) {
    std::snprintf(buf, sizeof buf, "%.2f GB", gb);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f MB", bytes / double(1ull << 20));
  }
  return buf;
}

void check_pattern_memory(const PatternMemoryEstimate& estimate, int width, int height, const PatternParams& params,
                          int threads, double max_gb, std::uint64_t available, const std::string& flag) {
  const double budget = max_gb > 0 ? max_gb * double(1ull << 30) : double(available);
  if (!(budget > 0)) return;  // no budget given and the machine's memory unknown
  const std::uint64_t bytes = estimate.total();
  if (double(bytes) <= budget) return;
  const std::string limit = max_gb > 0 ? "the memory budget of " + memory_text(budget) + " (" + flag + ")"
                                       : "the machine's available memory (" + memory_text(budget) + ")";
  throw Error("a " + std::to_string(width) + "x" + std::to_string(height) + " optimisation (" +
              std::to_string(params.candidates) + " candidates, " + std::to_string(resolved_threads(threads)) +
              " threads, objective " + params.objective + ") needs about " + memory_text(double(bytes)) + " (" +
              std::to_string(bytes) + " bytes: frame " + memory_text(double(estimate.frame)) + ", " +
              std::to_string(estimate.instance_count) + " instances " + memory_text(double(estimate.instances)) +
              ", candidates " + memory_text(double(estimate.candidates)) + ", output " +
              memory_text(double(estimate.host)) + "), more than " + limit + ": lower the size or the candidates" +
              (flag.empty() ? std::string() : ", or raise " + flag));
}

}  // namespace chiaro
