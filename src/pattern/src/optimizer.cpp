#include "chiaro/pattern/optimizer.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <chrono>
#include <cmath>
#include <limits>

#include "chiaro/core/error.h"
#include "chiaro/core/image_write.h"
#include "chiaro/core/rng.h"

namespace chiaro {

namespace {

constexpr std::uint32_t kOne = 65535;  // quantised V = 1
// The tiles (16 px; the soft objective's 8 px) are bookkeeping, not part of the design: a
// candidate's delta is exact for any tile size, and tiles only decide which changes form one
// part for merging. So they stay pixels at every size (at larger sizes, finer on the plane:
// as many or more independent parts). Measured with these tiles (the built-in guide, 60
// iterations, K = 12): 3162, 3154, 3152 and 3153 instances, mean transmittance 0.210,
// 0.207, 0.208 and 0.208 at 512, 1024, 2048 and 4096 px (PatternScale.TheSameDesignAt512And1024).
constexpr int kTile = 16;
// The soft objective's tiles: finer, so that a candidate re-scores and restores little more
// than the pixels its change reaches.
constexpr int kSoftTile = 8;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Rng stream for the initial pattern; candidates use streams (iteration >= 1, k).
constexpr std::uint64_t kInitialStream = 0;
constexpr std::int64_t kSoftOne = std::int64_t(1) << 24;  // B = 1, and a pixel's cost unit 2^-24
// Aimed perturbation (merging, sharp objective): an instance with error e is perturbed with
// probability perturb_fraction * (e + f * mean) / ((1 + f) * mean), f this floor.
constexpr double kAimFloor = 0.25;
// Stop polls inside an iteration: every kPollInstances instances or cells a candidate draws,
// every kPollChanges changes it rasterizes, every kPollParts parts merged (each a few ms at most).
constexpr std::size_t kPollInstances = 4096, kPollChanges = 256, kPollParts = 16384;
// The set-up's bands (rows of pixels; a multiple of kTile) and chunks (instances, tiles),
// each one parallel_for item that polls the stop request (build()).
constexpr std::size_t kBuildRows = 64, kBuildChunk = std::size_t(1) << 20;

int wrap_index(int i, int n) { return ((i % n) + n) % n; }

template <class T>
void copy_rect(const T* from, T* to, int width, int x0, int y0, int x1, int y1) {
  for (int y = y0; y < y1; ++y) {
    const std::size_t o = std::size_t(y) * width;
    std::copy(from + o + x0, from + o + x1, to + o + x0);
  }
}

// The local prefix sums (optimizer.h, loc_shadow_) of value(i) (i = y * width + x) over the
// pixels of one tile r: entry (x, y) = the sum over [r.x0, x] x [r.y0, y].
template <class T, class F>
void local_prefix(T* loc, int width, const EvaluationCell& r, const F& value) {
  for (int y = r.y0; y < r.y1; ++y) {
    const std::size_t o = std::size_t(y) * width;
    T* row = loc + o;
    const T* above = y > r.y0 ? row - width : nullptr;
    T run = 0;
    for (int x = r.x0; x < r.x1; ++x) {
      run = T(run + value(o + std::size_t(x)));
      row[x] = above ? T(run + above[x]) : run;
    }
  }
}

// The sum over the pixel rectangle [x0, x1) x [y0, y1) (within the image) from local prefix
// sums: each 16-px tile it meets adds its part (at most 4 entries). Exact integers.
template <class T>
std::int64_t local_sum(const T* loc, int width, int x0, int y0, int x1, int y1) {
  if (x1 <= x0 || y1 <= y0) return 0;
  auto at = [&](int x, int y) { return std::int64_t(loc[std::size_t(y) * width + x]); };
  std::int64_t s = 0;
  for (int ty = y0 - y0 % kTile; ty < y1; ty += kTile) {
    const int ya = std::max(y0, ty), yb = std::min(y1, ty + kTile) - 1;
    for (int tx = x0 - x0 % kTile; tx < x1; tx += kTile) {
      const int xa = std::max(x0, tx), xb = std::min(x1, tx + kTile) - 1;
      std::int64_t v = at(xb, yb);
      if (xa > tx) v -= at(xa - 1, yb);
      if (ya > ty) {
        v -= at(xb, ya - 1);
        if (xa > tx) v += at(xa - 1, ya - 1);
      }
      s += v;
    }
  }
  return s;
}

// The weights' bounds (optimizer.h, "Weights"): a 16-px tile's weighted cost fits 32 bits,
// a tile's sum of weights 16 bits, and the total cost at 8192^2 leaves room in 64 bits.
static_assert(std::uint64_t(kTile) * kTile * kOne * kWeightLevels <= 0xffffffffu, "a tile's weighted cost fits 32 bits");
static_assert(std::uint64_t(kTile) * kTile * kWeightLevels <= 0xffffu, "a tile's weight sum fits 16 bits");
static_assert(std::uint64_t(8192) * 8192 * kSoftOne * kWeightLevels < (std::uint64_t(1) << 63),
              "the soft objective's weighted total at 8192^2 fits");

// Resizes v to n zeros in steps (reserved first, so that nothing moves: each step zero-fills,
// hence first touches, only its own part), calling stop() between them: false when a stop
// came first (v keeps the size reached; a later call goes on from there).
template <class T, class F>
bool grow_polled(std::vector<T>& v, std::size_t n, const F& stop) {
  constexpr std::size_t kStep = std::size_t(1) << 22;
  v.reserve(n);
  while (v.size() < n) {
    v.resize(std::min(n, v.size() + kStep));
    if (stop()) return false;
  }
  return true;
}

}  // namespace

std::vector<std::uint8_t> quantise_weight(const Image& weight, const std::string& what, double* scale) {
  if (weight.channels != 1 || weight.empty()) throw Error("pattern: " + what + " must be a non-empty 1-channel image");
  float top = 0.0f;
  for (std::size_t i = 0; i < weight.pixels.size(); ++i) {
    const float v = weight.pixels[i];
    if (!(v >= 0.0f) || !std::isfinite(v)) {
      const int x = int(i % std::size_t(weight.width)), y = int(i / std::size_t(weight.width));
      throw Error("pattern: " + what + "'s pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") = " + to_text(v) +
                  (std::isnan(v) ? " is not a number" : v < 0.0f ? " is negative" : " is not finite"));
    }
    top = std::max(top, v);
  }
  if (!(top > 0.0f)) throw Error("pattern: " + what + " is 0 everywhere (no pixel would count)");
  std::vector<std::uint8_t> q(weight.pixels.size());
  const double k = double(kWeightLevels) / double(top);
  for (std::size_t i = 0; i < q.size(); ++i) {
    const float v = weight.pixels[i];
    q[i] = v > 0.0f ? std::uint8_t(std::clamp<long>(std::lround(double(v) * k), 1, kWeightLevels)) : 0;
  }
  if (scale) *scale = double(top) / double(kWeightLevels);
  return q;
}

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::None: return "none";
    case StopReason::TargetZ: return "target_z";
    case StopReason::TimeLimit: return "time_limit";
    case StopReason::MaxIterations: return "max_iterations";
    case StopReason::Interrupted: return "interrupted";
  }
  return "none";
}

double create_probability(double g, double lambda_create) {
  return g > lambda_create ? (g - lambda_create) / (1.0 - lambda_create) : 0.0;
}

double delete_probability(double g, double lambda_delete) {
  return g < lambda_delete ? (g - lambda_delete) / (-1.0 - lambda_delete) : 0.0;
}

/// A candidate is stored as its changes to the reference, in reference order.
struct PatternOptimizer::Candidate : CandidateChanges {
  std::uint64_t cost = 0;
  bool sharp_scored = false;  ///< scored by the sharp z (the soft objective's empty reference)
  // The sharp objective's parts (merging): the changes (deleted, then modified, then created,
  // numbered in that order) fall into parts, the connected groups of changes whose touched
  // 16-px tiles overlap; a part's delta is the sum of its tiles' cost changes, exact and
  // independent of the other parts (a tile's cost depends only on its own pixels).
  struct Part {
    std::int64_t delta = 0;
    std::uint32_t tile_begin = 0, tile_end = 0;      ///< its tiles: part_tiles[tile_begin, tile_end)
    std::uint32_t change_begin = 0, change_end = 0;  ///< its changes: part_changes[change_begin, change_end)
  };
  std::vector<Part> parts;
  std::vector<std::uint32_t> part_tiles, part_changes;
  std::size_t changes() const { return deleted.size() + modified.size() + created.size(); }
  void clear() {
    deleted.clear();
    modified.clear();
    created.clear();
    parts.clear();
    part_tiles.clear();
    part_changes.clear();
  }
};

/// Per-thread scratch: a copy of the reference coverage, kept equal to it between candidates.
struct PatternOptimizer::Worker {
  std::vector<std::uint16_t> counts;
  TileSet dirty;
  std::vector<float> scratch;
  InstanceCoverage coverage;  ///< a changed instance's footprint, for the region check
  // The soft objective: copies of each layer's counts and blur, the tiles whose counts a
  // candidate changed (per layer) and the tiles whose blur it changed.
  std::vector<std::vector<std::uint16_t>> layer_counts;
  std::vector<std::vector<std::int32_t>> layer_blur;
  std::vector<TileSet> layer_dirty;
  std::vector<TileSet> blur_dirty;  ///< per layer the tiles whose blur it changed
  TileSet soft_dirty;               ///< their union
  std::vector<const std::int32_t*> blurs;
  // The sharp objective's parts: per tile the first change that touched it (-1: none), the
  // tiles one change touches, a union-find over the changes and their parts.
  std::vector<std::int32_t> owner, soft_owner;  ///< per 16-px tile / per soft tile
  TileSet change, change_soft, grown;  ///< a change's 16-px tiles; its soft tiles, and those grown by the kernels
  std::vector<std::uint32_t> parent, touched, part_of;

  std::uint32_t find(std::uint32_t j) {
    while (parent[j] != j) j = parent[j] = parent[parent[j]];
    return j;
  }
  /// Change `c` touched `tiles`: it joins the part of every change that touched one before.
  void join(std::uint32_t c, const std::vector<std::uint32_t>& tiles, std::vector<std::int32_t>& own) {
    parent[c] = c;
    for (std::uint32_t t : tiles) {
      if (own[t] < 0) {
        own[t] = std::int32_t(c);
        touched.push_back(t);
      } else {
        const std::uint32_t a = find(std::uint32_t(own[t])), b = find(c);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the root is the part's first change
      }
    }
  }
  /// The candidate's parts (in the order of their first change), their changes and tiles
  /// (`touched`, owned in `own`) as contiguous ranges; deltas 0.
  void make_parts(Candidate& c, const std::vector<std::int32_t>& own) {
    const std::size_t n = c.changes();
    part_of.assign(n, 0);
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint32_t r = find(i);
      if (r == i) {
        part_of[i] = std::uint32_t(c.parts.size());
        c.parts.emplace_back();
      } else {
        part_of[i] = part_of[r];
      }
      ++c.parts[part_of[i]].change_end;  // counts first
    }
    for (std::uint32_t t : touched) ++c.parts[part(t, own)].tile_end;
    std::uint32_t at_tile = 0, at_change = 0;
    for (Candidate::Part& q : c.parts) {
      q.tile_begin = at_tile;
      at_tile += q.tile_end;
      q.tile_end = q.tile_begin;
      q.change_begin = at_change;
      at_change += q.change_end;
      q.change_end = q.change_begin;
    }
    c.part_tiles.resize(at_tile);
    c.part_changes.resize(at_change);
    for (std::uint32_t i = 0; i < n; ++i) c.part_changes[c.parts[part_of[i]].change_end++] = i;
    for (std::uint32_t t : touched) {
      Candidate::Part& q = c.parts[part(t, own)];
      c.part_tiles[q.tile_end++] = t;
    }
  }
  std::uint32_t part(std::uint32_t tile, const std::vector<std::int32_t>& own) {
    return part_of[find(std::uint32_t(own[tile]))];
  }
};

/// One layer of the soft objective.
struct PatternOptimizer::SoftLayer {
  int kw = 1, kh = 1, kx = 0, ky = 0;  ///< kernel size and centre
  std::vector<std::int32_t> weights;   ///< kw * kh, row-major, summing to exactly 2^24
  std::vector<int> first, last;        ///< per kernel row its nonzero weights' range [first, last) (first = last: none)
  std::vector<std::int32_t> prefix;    ///< per kernel row (kw + 1 each) the prefix sums of its weights
  std::vector<std::uint16_t> counts;   ///< the reference's coverage counts of this layer
  std::vector<std::int32_t> blur;      ///< B = K * C of the reference, units of 2^-24
};

PatternOptimizer::PatternOptimizer(Image guide, std::vector<ElementalShape> shapes, PatternParams params,
                                   ExecutionContext& context, SoftModel soft)
    : params_(std::move(params)),
      shapes_(std::move(shapes)),
      poll_instances_(kPollInstances),
      poll_changes_(kPollChanges),
      poll_parts_(kPollParts),
      context_(context),
      pool_(context.pool()) {
  params_.validate();
  if (shapes_.empty()) throw Error("pattern: no elemental shape given");
  if (guide.channels != 1 || guide.empty()) throw Error("pattern: the guide must be a non-empty 1-channel image");
  width_ = guide.width;
  height_ = guide.height;
  params_.width = width_;
  params_.height = height_;
  frame_ = PlaneFrame{width_, height_, params_.shape_size, params_.wrap};
  const std::size_t n = std::size_t(width_) * height_;
  guide_q_.resize(n);
  // In bands of rows on the pool (each pixel on its own: the same bytes for any thread count).
  pool_.parallel_for((std::size_t(height_) + kBuildRows - 1) / kBuildRows, [&](std::size_t b, int) {
    const std::size_t i0 = b * kBuildRows * std::size_t(width_), i1 = std::min(n, i0 + kBuildRows * std::size_t(width_));
    for (std::size_t i = i0; i < i1; ++i) {
      // std::lround of q in [0, 65535] (NaN: 0, as lround's LONG_MIN cast), without the
      // library call: q + 0.5 is exact in double, so its truncation rounds half away from 0.
      const float q = std::clamp(guide.pixels[i], 0.0f, 1.0f) * float(kOne);
      guide_q_[i] = q >= 0.5f ? std::uint16_t(double(q) + 0.5) : std::uint16_t(0);
    }
  });
  guide = Image();  // (its floats are not needed any more)
  pending_ = TileSet(width_, height_, kTile);
  cell_px_ = params_.cell_pixels(width_);  // cell_size is a fraction of the plane width
  for (int y = 0; y < height_; y += cell_px_) {
    for (int x = 0; x < width_; x += cell_px_) {
      lattice_.push_back({x, y, std::min(x + cell_px_, width_), std::min(y + cell_px_, height_)});
    }
  }
  // The frame's tables (the guide's shadow sums, the cells' tables, the reference's counts
  // and costs) are made by build(), when first needed (see "Set-up" in optimizer.h).

  // The initial pattern.
  Rng rng(params_.seed, kInitialStream, 0);
  for (int i = 0; i < params_.initial_instances; ++i) {
    reference_.push_back(random_instance(rng, 0.0, 0.0, width_, height_));
  }
  tiles_ = TileSet(width_, height_, kTile);
  for (int w = 0; w < pool_.size(); ++w) {
    auto worker = std::make_unique<Worker>();
    worker->dirty = TileSet(width_, height_, kTile);
    worker->change = TileSet(width_, height_, kTile);
    worker->owner.assign(std::size_t(worker->dirty.tiles_x()) * worker->dirty.tiles_y(), -1);
    workers_.push_back(std::move(worker));
  }
  for (int k = 0; k < params_.candidates; ++k) candidates_.push_back(std::make_unique<Candidate>());
  merged_ = std::make_unique<Candidate>();
  if (params_.objective == "soft") {
    const std::string what = "pattern.objective = \"soft\": ";
    if (soft.kernels.empty()) throw Error(what + "no soft mask model ([soften] layers and kernels) was given");
    if (soft.kernels.size() > 4) throw Error(what + "at most 4 layers, not " + std::to_string(soft.kernels.size()));
    if (soft.shares.size() != soft.kernels.size()) throw Error(what + "one share per layer's kernel is needed");
    if ((soft.edges == SoftModel::Edges::Wrap) != params_.wrap) {
      throw Error(what + (params_.wrap ? "pattern.wrap = true needs soften.tile = true (a circular blur)"
                                       : "soften.tile = true needs pattern.wrap = true (instances wrapping the edges)"));
    }
    soft_edges_ = soft.edges;
    guide48_.resize(n);
    for (std::size_t i = 0; i < n; ++i) guide48_[i] = std::llround(double(guide_q_[i]) * (0x1p48 / double(kOne)));
    for (double share : soft.shares) {
      if (!(share > 0 && std::isfinite(share))) throw Error(what + "a layer's share must be positive");
    }
    soft_shares_.emplace(soft.shares);
    for (std::size_t l = 0; l < soft.kernels.size(); ++l) {
      const Image& k = soft.kernels[l];
      const std::string name = what + "layer " + std::to_string(l) + "'s kernel ";
      if (k.channels != 1 || k.width % 2 == 0 || k.height % 2 == 0) throw Error(name + "must be 1 channel of odd sizes");
      if (k.width > width_ || k.height > height_) {
        throw Error(name + "(" + std::to_string(k.width) + "x" + std::to_string(k.height) + ") is larger than the " +
                    std::to_string(width_) + "x" + std::to_string(height_) + " optimisation size");
      }
      double sum = 0;
      for (float v : k.pixels) {
        if (!(v >= 0.0f && std::isfinite(v))) throw Error(name + "has a negative or non-finite value");
        sum += v;
      }
      if (!(sum > 0)) throw Error(name + "is all zero");
      SoftLayer layer;
      layer.kw = k.width;
      layer.kh = k.height;
      layer.kx = k.width / 2;
      layer.ky = k.height / 2;
      layer.weights.resize(k.pixels.size());
      std::int64_t qsum = 0;
      std::size_t largest = 0;
      for (std::size_t i = 0; i < k.pixels.size(); ++i) {
        layer.weights[i] = std::int32_t(std::llround(double(k.pixels[i]) / sum * double(kSoftOne)));
        qsum += layer.weights[i];
        if (k.pixels[i] > k.pixels[largest]) largest = i;
      }
      layer.weights[largest] += std::int32_t(kSoftOne - qsum);  // exactly 2^24: B stays in [0, 2^24]
      for (int j = 0; j < layer.kh; ++j) {
        const std::int32_t* row = layer.weights.data() + std::size_t(j) * layer.kw;
        int a = 0, b = layer.kw;
        while (a < b && row[a] == 0) ++a;
        while (b > a && row[b - 1] == 0) --b;
        layer.first.push_back(a);
        layer.last.push_back(b);
        layer.prefix.push_back(0);
        for (int i = 0; i < layer.kw; ++i) layer.prefix.push_back(layer.prefix.back() + row[i]);
      }
      soft_layers_.push_back(std::move(layer));
    }
    for (auto& w : workers_) {
      w->layer_dirty.assign(soft_layers_.size(), TileSet(width_, height_, kSoftTile));
      w->blur_dirty.assign(soft_layers_.size(), TileSet(width_, height_, kSoftTile));
      w->soft_dirty = TileSet(width_, height_, kSoftTile);
      w->change_soft = TileSet(width_, height_, kSoftTile);
      w->grown = TileSet(width_, height_, kSoftTile);
      w->soft_owner.assign(std::size_t(w->grown.tiles_x()) * w->grown.tiles_y(), -1);
    }
  }
  set_instances(std::move(reference_));  // (built when first needed)
}

void PatternOptimizer::soft_scatter(const SoftLayer& layer, int qx, int qy, int sign, std::int32_t* blur) const {
  // out(p) = sum_d K(d) C(p - d) with C extended beyond the frame by the edge rule: the pixel
  // q reaches p = v + d for each of its virtual positions v (itself and, mirrored, its
  // reflections across the near edges).
  int vx[3], vy[3], nx = 0, ny = 0;
  vx[nx++] = qx;
  vy[ny++] = qy;
  if (soft_edges_ == SoftModel::Edges::Mirror) {
    if (qx < layer.kx) vx[nx++] = -1 - qx;
    if (qx >= width_ - layer.kx) vx[nx++] = 2 * width_ - 1 - qx;
    if (qy < layer.ky) vy[ny++] = -1 - qy;
    if (qy >= height_ - layer.ky) vy[ny++] = 2 * height_ - 1 - qy;
  }
  const bool wrap = soft_edges_ == SoftModel::Edges::Wrap;
  for (int b = 0; b < ny; ++b) {
    for (int j = 0; j < layer.kh; ++j) {
      const int k0 = layer.first[std::size_t(j)], k1 = layer.last[std::size_t(j)];
      if (k0 == k1) continue;
      int py = vy[b] + j - layer.ky;
      if (wrap) {
        py = wrap_index(py, height_);
      } else if (py < 0 || py >= height_) {
        continue;
      }
      std::int32_t* row = blur + std::size_t(py) * width_;
      const std::int32_t* w = layer.weights.data() + std::size_t(j) * layer.kw;
      for (int a = 0; a < nx; ++a) {
        const int base = vx[a] - layer.kx;
        if (wrap) {
          for (int i = k0; i < k1; ++i) row[wrap_index(base + i, width_)] += sign * w[i];
          continue;
        }
        const int i0 = std::max(k0, -base), i1 = std::min(k1, width_ - base);
        if (sign > 0) {
          for (int i = i0; i < i1; ++i) row[base + i] += w[i];
        } else {
          for (int i = i0; i < i1; ++i) row[base + i] -= w[i];
        }
      }
    }
  }
}

void PatternOptimizer::soft_scatter_run(const SoftLayer& layer, int x0, int x1, int qy, int sign,
                                        std::int32_t* blur) const {
  // The pixels [x0, x1) of row qy all changed by `sign`: per kernel row, each output pixel p
  // gains the sum of the weights w[p + kx - x] over the run, a difference of prefix sums;
  // the same integers as soft_scatter of each pixel. (Not for Wrap.)
  int ax[3], bx[3], vy[3], nx = 0, ny = 0;
  ax[nx] = x0;
  bx[nx++] = x1;
  vy[ny++] = qy;
  if (soft_edges_ == SoftModel::Edges::Mirror) {
    // Mirror images of the whole run; the parts of them that reach no pixel are clipped below.
    if (x0 < layer.kx) {
      ax[nx] = -x1;
      bx[nx++] = -x0;
    }
    if (x1 - 1 >= width_ - layer.kx) {
      ax[nx] = 2 * width_ - x1;
      bx[nx++] = 2 * width_ - x0;
    }
    if (qy < layer.ky) vy[ny++] = -1 - qy;
    if (qy >= height_ - layer.ky) vy[ny++] = 2 * height_ - 1 - qy;
  }
  for (int b = 0; b < ny; ++b) {
    for (int j = 0; j < layer.kh; ++j) {
      const int k0 = layer.first[std::size_t(j)], k1 = layer.last[std::size_t(j)];
      if (k0 == k1) continue;
      const int py = vy[b] + j - layer.ky;
      if (py < 0 || py >= height_) continue;
      std::int32_t* row = blur + std::size_t(py) * width_;
      const std::int32_t* pre = layer.prefix.data() + std::size_t(j) * (layer.kw + 1);
      const std::int32_t* w = layer.weights.data() + std::size_t(j) * layer.kw;
      for (int a = 0; a < nx; ++a) {
        if (bx[a] - ax[a] <= 4) {  // a short run: each pixel's kernel row added directly (the same integers)
          for (int x = ax[a]; x < bx[a]; ++x) {
            const int base = x - layer.kx;
            const int i0 = std::max(k0, -base), i1 = std::min(k1, width_ - base);
            if (sign > 0) {
              for (int i = i0; i < i1; ++i) row[base + i] += w[i];
            } else {
              for (int i = i0; i < i1; ++i) row[base + i] -= w[i];
            }
          }
          continue;
        }
        // p reaches the run where p + kx - x is in [k0, k1) for some x in [ax, bx).
        const int p0 = std::max(0, ax[a] - layer.kx + k0), p1 = std::min(width_, bx[a] - 1 - layer.kx + k1);
        for (int p = p0; p < p1; ++p) {
          const int hi = std::min(p + layer.kx - ax[a] + 1, layer.kw), lo = std::max(p + layer.kx - bx[a] + 1, 0);
          const std::int32_t v = pre[hi] - pre[lo];
          row[p] += sign > 0 ? v : -v;
        }
      }
    }
  }
}

void PatternOptimizer::soft_mark(const SoftLayer& layer, int x0, int y0, int x1, int y1, TileSet& dirty) const {
  // The changed pixels [x0, x1] x [y0, y1] reach [x0 - kx, x1 + kx] x [y0 - ky, y1 + ky];
  // their mirror images land inside that box clipped to the frame.
  int gx0 = x0 - layer.kx, gx1 = x1 + (layer.kw - 1 - layer.kx);
  int gy0 = y0 - layer.ky, gy1 = y1 + (layer.kh - 1 - layer.ky);
  if (soft_edges_ != SoftModel::Edges::Wrap) {
    dirty.mark(std::max(gx0, 0), std::max(gy0, 0), std::min(gx1, width_ - 1), std::min(gy1, height_ - 1));
    return;
  }
  auto ranges = [](int a, int b, int n, int out[4]) {
    if (b - a + 1 >= n) {
      out[0] = 0;
      out[1] = n - 1;
      return 1;
    }
    const int s = wrap_index(a, n), e = s + (b - a);
    out[0] = s;
    out[1] = std::min(e, n - 1);
    if (e < n) return 1;
    out[2] = 0;
    out[3] = e - n;
    return 2;
  };
  int rx[4], ry[4];
  const int nx = ranges(gx0, gx1, width_, rx), ny = ranges(gy0, gy1, height_, ry);
  for (int b = 0; b < ny; ++b)
    for (int a = 0; a < nx; ++a) dirty.mark(rx[2 * a], ry[2 * b], rx[2 * a + 1], ry[2 * b + 1]);
}

bool PatternOptimizer::soft_blur(const std::vector<std::uint16_t>& counts, const SoftLayer& layer,
                                 std::vector<std::int32_t>& out) const {
  out.assign(std::size_t(width_) * height_, 0);
  const bool wrap = soft_edges_ == SoftModel::Edges::Wrap;
  for (int y = 0; y < height_; ++y) {
    if (stopping()) return false;  // a row's scatter: a few ms at most (soft_init's polls)
    const std::uint16_t* c = counts.data() + std::size_t(y) * width_;
    for (int x = 0; x < width_;) {
      if (!c[x]) {
        ++x;
        continue;
      }
      int e = x;
      while (e < width_ && c[e]) ++e;
      if (wrap) {
        for (int q = x; q < e; ++q) soft_scatter(layer, q, y, +1, out.data());
      } else {
        soft_scatter_run(layer, x, e, y, +1, out.data());
      }
      x = e;
    }
  }
  return true;
}

double PatternOptimizer::soft_pixel_value(std::size_t i, const std::int32_t* const* blurs) const {
  double m = 1.0;
  for (std::size_t l = 0; l < soft_layers_.size(); ++l) m *= 1.0 - double(blurs[l][i]) * 0x1p-24;
  return m;
}

// The soft cost of a pixel, in integers: M in units of 2^-48 is the product of the layers'
// transmittances T_l = 2^24 - B_l (for more than two layers the leading ones are multiplied
// in units of 2^-24, rounded half up, then times the last); the cost is |V - M| in units of
// 2^-24, rounded half up, with V in units of 2^-48 (guide48_, from the 16-bit guide).
inline std::uint64_t soft_cost_48(std::int64_t guide48, std::int64_t m48) {
  const std::int64_t d = guide48 - m48;
  return std::uint64_t(((d < 0 ? -d : d) + (kSoftOne >> 1)) >> 24);
}

inline std::int64_t soft_m48(std::size_t i, const std::int32_t* const* blurs, std::size_t layers) {
  std::int64_t m = kSoftOne - blurs[0][i];
  if (layers == 1) return m << 24;
  for (std::size_t l = 1; l + 1 < layers; ++l) m = (m * (kSoftOne - blurs[l][i]) + (kSoftOne >> 1)) >> 24;
  return m * (kSoftOne - blurs[layers - 1][i]);
}

std::uint64_t PatternOptimizer::soft_pixel_cost(std::size_t i, const std::int32_t* const* blurs) const {
  const std::uint64_t cost = soft_cost_48(guide48_[i], soft_m48(i, blurs, soft_layers_.size()));
  return weight_q_.empty() ? cost : cost * weight_q_[i];
}

std::uint64_t PatternOptimizer::soft_tile_cost(const std::int32_t* const* blurs, std::uint32_t tile) const {
  const EvaluationCell r = soft_rect(tile);
  std::uint64_t cost = 0;
  const std::size_t layers = soft_layers_.size();
  if (!weight_q_.empty()) {  // weighted: each pixel's cost times its weight
    for (int y = r.y0; y < r.y1; ++y) {
      const std::size_t o = std::size_t(y) * width_;
      for (int x = r.x0; x < r.x1; ++x) cost += soft_pixel_cost(o + std::size_t(x), blurs);
    }
    return cost;
  }
  for (int y = r.y0; y < r.y1; ++y) {
    const std::size_t o = std::size_t(y) * width_;
    const std::int64_t* g = guide48_.data() + o;
    if (layers == 2) {  // the common case, unrolled (the same integers as soft_pixel_cost)
      const std::int32_t* b0 = blurs[0] + o;
      const std::int32_t* b1 = blurs[1] + o;
      for (int x = r.x0; x < r.x1; ++x) cost += soft_cost_48(g[x], (kSoftOne - b0[x]) * (kSoftOne - b1[x]));
    } else {
      for (int x = r.x0; x < r.x1; ++x) cost += soft_cost_48(g[x], soft_m48(o + x, blurs, layers));
    }
  }
  return cost;
}

void PatternOptimizer::soft_shade(std::uint32_t tile) {
  const EvaluationCell r = soft_rect(tile);
  const std::int32_t* b[4] = {};
  for (std::size_t l = 0; l < soft_layers_.size(); ++l) b[l] = soft_layers_[l].blur.data();
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) {
      const std::size_t i = std::size_t(y) * width_ + x;
      soft_shadow_[i] = std::uint16_t((1.0 - soft_pixel_value(i, b)) * double(kOne) + 0.5);
    }
  }
}

bool PatternOptimizer::soft_init() {
  // In steps that each end with (or contain) a stop poll: the layers' counts, their blur row
  // by row, the tiles' costs in chunks on the pool, the workers' copies. A stop leaves the
  // state to be made again from the start (ready() keeps built_ false).
  const std::size_t n = std::size_t(width_) * height_;
  for (SoftLayer& layer : soft_layers_) {
    layer.counts.assign(n, 0);
    if (stopping()) return false;
  }
  for (std::size_t i = 0; i < reference_.size(); ++i) {
    if ((i + 1) % poll_changes_ == 0 && stopping()) return false;
    SoftLayer& layer = soft_layers_[std::size_t(reference_[i].layer)];
    apply_coverage(reference_cov_[i], +1, layer.counts.data(), width_, nullptr);
  }
  std::vector<const std::int32_t*> blurs;
  for (SoftLayer& layer : soft_layers_) {
    if (!soft_blur(layer.counts, layer, layer.blur)) return false;
    blurs.push_back(layer.blur.data());
  }
  soft_tiles_x_ = (width_ + kSoftTile - 1) / kSoftTile;
  soft_tile_cost_.resize(std::size_t(soft_tiles_x_) * std::size_t((height_ + kSoftTile - 1) / kSoftTile));
  soft_shadow_.resize(n);
  // Each tile's cost and shade are its own (the same integers on any thread); the total is
  // summed in tile order.
  constexpr std::size_t kTiles = 256;
  pool_.parallel_for((soft_tile_cost_.size() + kTiles - 1) / kTiles, [&](std::size_t b, int) {
    if (stopping()) return;
    for (std::size_t t = b * kTiles; t < std::min(soft_tile_cost_.size(), (b + 1) * kTiles); ++t) {
      soft_tile_cost_[t] = soft_tile_cost(blurs.data(), std::uint32_t(t));
      soft_shade(std::uint32_t(t));
    }
  });
  if (stopping()) return false;
  cost_ = 0;
  for (std::uint64_t c : soft_tile_cost_) cost_ += c;
  for (auto& w : workers_) {
    w->layer_counts.resize(soft_layers_.size());
    w->layer_blur.resize(soft_layers_.size());
    w->blurs.resize(soft_layers_.size());
    for (std::size_t l = 0; l < soft_layers_.size(); ++l) {
      w->layer_counts[l] = soft_layers_[l].counts;
      w->layer_blur[l] = soft_layers_[l].blur;
      w->blurs[l] = w->layer_blur[l].data();
      if (stopping()) return false;
    }
  }
  return true;
}

void PatternOptimizer::soft_apply(const Candidate& c, Worker& w, bool parts) const {
  auto layer_of = [&](const ShapeInstance& s) { return std::size_t(s.layer); };
  // Stop polls (in an accept too: prepare_accept's): a stop breaks off between changes or
  // between tiles, with every change made so far marked in layer_dirty and every blur change
  // in blur_dirty, for soft_restore.
  std::size_t polled = 0;
  bool cut = false;
  auto poll = [&](std::size_t every) { return cut || (++polled % every == 0 && (cut = stopping())); };
  if (parts) {
    // Each change's soft tiles go into its layer's dirty set and, grown by every layer's
    // kernel (a superset of the tiles whose blur it changes), join it to the changes that
    // reached them before: a part's blur changes stay within its grown tiles.
    w.parent.resize(c.changes());
    w.touched.clear();
    std::uint32_t j = 0;
    auto take = [&](std::size_t l) {
      for (std::uint32_t t : w.change_soft.tiles()) {
        const EvaluationCell r = soft_rect(t);
        w.layer_dirty[l].mark(r.x0, r.y0, r.x0, r.y0);
        for (const SoftLayer& layer : soft_layers_) soft_mark(layer, r.x0, r.y0, r.x1 - 1, r.y1 - 1, w.grown);
      }
      w.change_soft.clear();
    };
    auto join = [&] {
      w.join(j++, w.grown.tiles(), w.soft_owner);
      w.grown.clear();
    };
    for (std::uint32_t i : c.deleted) {
      if (poll(poll_changes_)) break;
      const std::size_t l = layer_of(reference_[i]);
      apply_coverage(reference_cov_[i], -1, w.layer_counts[l].data(), width_, &w.change_soft);
      take(l);
      join();
    }
    for (const auto& [i, s] : c.modified) {
      if (poll(poll_changes_)) break;
      const std::size_t l = layer_of(reference_[i]), m = layer_of(s);
      apply_coverage(reference_cov_[i], -1, w.layer_counts[l].data(), width_, &w.change_soft);
      take(l);
      rasterize_instance(shapes_[s.shape], s, frame_, +1, w.layer_counts[m].data(), &w.change_soft, w.scratch);
      take(m);
      join();
    }
    for (const ShapeInstance& s : c.created) {
      if (poll(poll_changes_)) break;
      const std::size_t m = layer_of(s);
      rasterize_instance(shapes_[s.shape], s, frame_, +1, w.layer_counts[m].data(), &w.change_soft, w.scratch);
      take(m);
      join();
    }
  } else {
    for (std::uint32_t i : c.deleted) {
      if (poll(poll_changes_)) break;
      const std::size_t l = layer_of(reference_[i]);
      apply_coverage(reference_cov_[i], -1, w.layer_counts[l].data(), width_, &w.layer_dirty[l]);
    }
    for (const auto& [i, s] : c.modified) {
      if (poll(poll_changes_)) break;
      const std::size_t l = layer_of(reference_[i]), m = layer_of(s);
      apply_coverage(reference_cov_[i], -1, w.layer_counts[l].data(), width_, &w.layer_dirty[l]);
      rasterize_instance(shapes_[s.shape], s, frame_, +1, w.layer_counts[m].data(), &w.layer_dirty[m], w.scratch);
    }
    for (const ShapeInstance& s : c.created) {
      if (poll(poll_changes_)) break;
      const std::size_t m = layer_of(s);
      rasterize_instance(shapes_[s.shape], s, frame_, +1, w.layer_counts[m].data(), &w.layer_dirty[m], w.scratch);
    }
  }
  if (cut) return;
  // The pixels whose coverage changed scatter their kernel into the blur.
  for (std::size_t l = 0; l < soft_layers_.size(); ++l) {
    const SoftLayer& layer = soft_layers_[l];
    const std::uint16_t* before = layer.counts.data();
    const std::uint16_t* after = w.layer_counts[l].data();
    std::int32_t* blur = w.layer_blur[l].data();
    for (std::uint32_t t : w.layer_dirty[l].tiles()) {
      if (poll(std::min<std::size_t>(16, poll_changes_))) return;  // the tiles scattered so far are marked in blur_dirty
      const EvaluationCell r = soft_rect(t);
      int x0 = width_, y0 = height_, x1 = -1, y1 = -1;
      const bool wrap = soft_edges_ == SoftModel::Edges::Wrap;
      for (int y = r.y0; y < r.y1; ++y) {
        const std::size_t o = std::size_t(y) * width_;
        // Most rows of a touched tile keep their counts (a moved instance changes its edge).
        if (r.x1 - r.x0 == kSoftTile) {
          static_assert(kSoftTile == 8);
          std::uint64_t b0, b1, a0, a1;
          std::memcpy(&b0, before + o + r.x0, 8);
          std::memcpy(&b1, before + o + r.x0 + 4, 8);
          std::memcpy(&a0, after + o + r.x0, 8);
          std::memcpy(&a1, after + o + r.x0 + 4, 8);
          if (b0 == a0 && b1 == a1) continue;
        } else if (std::equal(before + o + r.x0, before + o + r.x1, after + o + r.x0)) {
          continue;
        }
        for (int x = r.x0; x < r.x1;) {
          const bool b = before[o + x] != 0, a = after[o + x] != 0;
          if (a == b) {
            ++x;
            continue;
          }
          int e = x + 1;  // the run of pixels changed the same way
          while (e < r.x1 && (before[o + e] != 0) == b && (after[o + e] != 0) == a) ++e;
          if (wrap) {
            for (int q = x; q < e; ++q) soft_scatter(layer, q, y, a ? +1 : -1, blur);
          } else {
            soft_scatter_run(layer, x, e, y, a ? +1 : -1, blur);
          }
          x0 = std::min(x0, x);
          x1 = std::max(x1, e - 1);
          y0 = std::min(y0, y);
          y1 = std::max(y1, y);
          x = e;
        }
      }
      if (x1 >= 0) soft_mark(layer, x0, y0, x1, y1, w.blur_dirty[l]);
    }
  }
  // The tiles to re-score: where any layer's blur changed.
  for (std::size_t l = 0; l < soft_layers_.size(); ++l) {
    for (std::uint32_t t : w.blur_dirty[l].tiles()) {
      const EvaluationCell r = soft_rect(t);
      w.soft_dirty.mark(r.x0, r.y0, r.x0, r.y0);
    }
  }
}

void PatternOptimizer::soft_restore(Worker& w) const {
  for (std::size_t l = 0; l < soft_layers_.size(); ++l) {
    for (std::uint32_t t : w.layer_dirty[l].tiles()) {
      const EvaluationCell r = soft_rect(t);
      copy_rect(soft_layers_[l].counts.data(), w.layer_counts[l].data(), width_, r.x0, r.y0, r.x1, r.y1);
    }
    w.layer_dirty[l].clear();
    for (std::uint32_t t : w.blur_dirty[l].tiles()) {
      const EvaluationCell r = soft_rect(t);
      copy_rect(soft_layers_[l].blur.data(), w.layer_blur[l].data(), width_, r.x0, r.y0, r.x1, r.y1);
    }
    w.blur_dirty[l].clear();
  }
  w.soft_dirty.clear();
}

void PatternOptimizer::apply_coverages(const std::vector<InstanceCoverage>& coverages, std::uint16_t* counts) {
  // Every coverage added (+1) to counts, in parallel by bands of rows: each band adds the
  // spans in its rows of the instances whose boxes meet it.
  const int bands = std::max(1, std::min(height_, 4 * pool_.size()));
  if (bands == 1 || coverages.size() < 64) {
    for (const InstanceCoverage& cov : coverages) apply_coverage(cov, +1, counts, width_, nullptr);
    return;
  }
  pool_.parallel_for(std::size_t(bands), [&](std::size_t b, int) {
    if (stopping()) return;  // (build() gives up, and makes the counts again)
    const int y0 = int(std::int64_t(height_) * std::int64_t(b) / bands);
    const int y1 = int(std::int64_t(height_) * std::int64_t(b + 1) / bands);
    for (const InstanceCoverage& cov : coverages) {
      bool meets = false;
      for (int q = 0; q < cov.box_count && !meets; ++q) meets = cov.boxes[std::size_t(q)].y0 < y1 && cov.boxes[std::size_t(q)].y1 >= y0;
      if (!meets) continue;
      for (const Span& sp : cov.spans) {
        if (sp.y < y0 || sp.y >= y1) continue;
        std::uint16_t* row = counts + std::size_t(sp.y) * width_;
        for (int x = sp.x0; x < sp.x1; ++x) row[x] = std::uint16_t(row[x] + 1);
      }
    }
  });
}

void PatternOptimizer::set_instances(std::vector<ShapeInstance> instances) {
  for (const ShapeInstance& s : instances) {
    if (s.shape >= shapes_.size()) throw Error("pattern: instance refers to shape " + std::to_string(s.shape) +
                                               " but there are " + std::to_string(shapes_.size()) + " shapes");
  }
  drop_stage();  // an edit in the coarse stage ends it (coarse_to_fine.cpp)
  reference_ = std::move(instances);
  if (soft()) soft_shares_->assign(reference_, params_.seed);  // as soften's "random" assignment
  // The reference's coverage, counts and costs are made by build(), when first needed.
  built_ = false;
  cells_valid_ = false;
  cells_full_ = true;
  update_frozen();  // (with a region: builds now, the frozen instances need the coverage)
}

void PatternOptimizer::ready() const {
  // The reference's coverage, counts and costs: what z() and reference_mask() read (the
  // state is this optimiser's own, used by one thread at a time: optimizer.h). Polled like
  // build() (inside an iteration, build()'s first part; a const reader polls no stop).
  if (built_) return;
  PatternOptimizer& o = *const_cast<PatternOptimizer*>(this);
  const std::size_t n = std::size_t(width_) * height_;
  auto stop = [this] { return stopping(); };
  if (!grow_polled(o.counts_, n, stop)) return;
  pool_.parallel_for((n + kBuildChunk - 1) / kBuildChunk, [&](std::size_t b, int) {
    if (stopping()) return;
    std::fill(o.counts_.begin() + std::ptrdiff_t(b * kBuildChunk), o.counts_.begin() + std::ptrdiff_t(std::min(n, (b + 1) * kBuildChunk)),
              std::uint16_t(0));
  });
  if (stopping()) return;
  o.reference_cov_.assign(reference_.size(), {});
  constexpr std::size_t kChunk = 64;
  pool_.parallel_for((reference_.size() + kChunk - 1) / kChunk, [&](std::size_t b, int worker) {
    if (stopping()) return;
    std::vector<float>& scratch = workers_[std::size_t(worker)]->scratch;
    for (std::size_t i = b * kChunk; i < std::min(reference_.size(), (b + 1) * kChunk); ++i) {
      record_coverage(shapes_[reference_[i].shape], reference_[i], frame_, o.reference_cov_[i], scratch);
    }
  });
  if (stopping()) return;
  o.apply_coverages(reference_cov_, o.counts_.data());
  if (stopping()) return;
  o.tile_cost_.resize(std::size_t(tiles_.tiles_x()) * tiles_.tiles_y());
  pool_.parallel_for((tile_cost_.size() + 255) / 256, [&](std::size_t b, int) {
    if (stopping()) return;
    for (std::size_t t = b * 256; t < std::min(tile_cost_.size(), (b + 1) * 256); ++t) {
      o.tile_cost_[t] = std::uint32_t(tile_cost(counts_.data(), std::uint32_t(t)));
    }
  });
  if (stopping()) return;
  o.sharp_cost_ = 0;
  for (std::uint32_t cost : tile_cost_) o.sharp_cost_ += cost;
  o.cost_ = sharp_cost_;  // the soft objective's: soft_init
  if (soft() && !o.soft_init()) return;
  o.cells_valid_ = false;
  o.cells_full_ = true;
  o.frame_built_ = false;  // the workers' copies are made by build()
  o.built_ = true;
  o.update_frozen();
}

bool PatternOptimizer::build() {
  // Every part in parallel (bands of rows, chunks of instances or tiles), each item polling
  // the stop request: a stop leaves the part it cut off to be made again by the next build()
  // (or ready()). The same integers as in sequence: counts add modulo 2^16 in any order, and
  // the rest is per pixel, per instance or per tile.
  ready();  // the reference's part (all a reader needs)
  if (!built_) return false;
  if (frame_built_) return true;
  const std::size_t n = std::size_t(width_) * height_;
  // Once, in steps that each end with a poll (the tables' sizes say which are done): the
  // guide's shadow amount D(I) = 1 - V, as local prefix sums per 16-px tile (fixed), then the
  // cells' tables (filled by compute_cells). A stop between them keeps what is done.
  auto stop = [this] { return stopping(); };
  std::vector<std::uint32_t>* soft_cells = soft() ? &loc_soft_ : nullptr;
  if (soft_cells ? soft_cells->empty() : loc_cover_.empty()) {  // (made only once the shadow's sums are)
    if (!grow_polled(loc_shadow_, n, stop)) return false;
    if (has_weight() && !grow_polled(loc_weight_, n, stop)) return false;
    pool_.parallel_for((std::size_t(height_) + kBuildRows - 1) / kBuildRows, [&](std::size_t b, int) {
      if (stopping()) return;
      weigh_shadow(int(b * kBuildRows), std::min(height_, int((b + 1) * kBuildRows)));
    });
    if (stopping()) return false;
  }
  if (!(soft_cells ? grow_polled(*soft_cells, n, stop) : grow_polled(loc_cover_, n, stop))) return false;
  if (!soft() && merging() && !grow_polled(loc_err_, n, stop)) return false;
  // The workers' copies of the reference's counts (each kept equal to it between candidates),
  // in chunks (made again next time when a stop cuts them off).
  for (auto& w : workers_) {
    if (!grow_polled(w->counts, n, stop)) return false;
  }
  const std::size_t chunks = (n + kBuildChunk - 1) / kBuildChunk;
  pool_.parallel_for(workers_.size() * chunks, [&](std::size_t j, int) {
    if (stopping()) return;
    const std::size_t b = j % chunks, i0 = b * kBuildChunk, i1 = std::min(n, i0 + kBuildChunk);
    std::copy(counts_.begin() + std::ptrdiff_t(i0), counts_.begin() + std::ptrdiff_t(i1),
              workers_[j / chunks]->counts.begin() + std::ptrdiff_t(i0));
  });
  if (stopping()) return false;
  frame_built_ = true;
  return true;
}

void PatternOptimizer::set_iterations(int n) {
  if (n < 0) throw Error("pattern: the iteration count " + std::to_string(n) + " is negative");
  end_stage();
  iteration_ = n;
}

void PatternOptimizer::set_region(int x0, int y0, int x1, int y1) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, width_);
  y1 = std::min(y1, height_);
  if (x1 <= x0 || y1 <= y0) {
    throw Error("pattern: the region rectangle is empty within the " + std::to_string(width_) + "x" +
                std::to_string(height_) + " optimisation size");
  }
  Image mask(width_, height_, 1);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) mask.at(x, y) = 1.0f;
  }
  set_region(mask);
}

void PatternOptimizer::set_region(const Image& mask) {
  end_stage();
  if (mask.channels != 1 || mask.width != width_ || mask.height != height_) {
    throw Error("pattern: the region mask must be a 1-channel " + std::to_string(width_) + "x" + std::to_string(height_) +
                " image (the optimisation size), not " + std::to_string(mask.width) + "x" + std::to_string(mask.height) +
                " with " + std::to_string(mask.channels) + " channel(s)");
  }
  std::vector<std::uint8_t> region(std::size_t(width_) * height_);
  EvaluationCell box{width_, height_, 0, 0};
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const float v = mask.pixels[std::size_t(y) * width_ + x];
      if (!(v >= 0.0f && v <= 1.0f)) {
        throw Error("pattern: the region mask's pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") = " +
                    to_text(v) + " is not in [0, 1]");
      }
      if (v > 0.0f) {
        region[std::size_t(y) * width_ + x] = 1;
        box = {std::min(box.x0, x), std::min(box.y0, y), std::max(box.x1, x + 1), std::max(box.y1, y + 1)};
      }
    }
  }
  if (box.x1 <= box.x0) throw Error("pattern: the region mask has no pixel inside (every value is 0)");
  region_ = std::move(region);
  region_box_ = box;
  const std::size_t sw = std::size_t(width_) + 1;
  outside_prefix_.assign(sw * height_, 0);
  for (int y = 0; y < height_; ++y) {
    std::int32_t* row = outside_prefix_.data() + std::size_t(y) * sw;
    for (int x = 0; x < width_; ++x) row[x + 1] = row[x] + (region_[std::size_t(y) * width_ + x] ? 0 : 1);
  }
  update_frozen();
}

void PatternOptimizer::clear_region() {
  end_stage();
  region_.clear();
  outside_prefix_.clear();
  region_box_ = {};
  update_frozen();
}

Image PatternOptimizer::region() const {
  if (region_.empty()) return {};
  Image mask(width_, height_, 1);
  for (std::size_t i = 0; i < region_.size(); ++i) mask.pixels[i] = region_[i] ? 1.0f : 0.0f;
  return mask;
}

void PatternOptimizer::set_weight(const Image& weight) {
  if (weight.channels != 1 || weight.width != width_ || weight.height != height_) {
    throw Error("pattern: the weight map must be a 1-channel " + std::to_string(width_) + "x" + std::to_string(height_) +
                " image (the optimisation size), not " + std::to_string(weight.width) + "x" +
                std::to_string(weight.height) + " with " + std::to_string(weight.channels) + " channel(s)");
  }
  double scale = 1.0;
  std::vector<std::uint8_t> q = quantise_weight(weight, "the weight map", &scale);
  end_stage();
  // A constant map weighs every pixel alike: today's code path (the same bytes).
  if (std::all_of(q.begin(), q.end(), [&](std::uint8_t v) { return v == q.front(); })) q.clear();
  weight_q_ = std::move(q);
  weight_scale_ = weight_q_.empty() ? 1.0 : scale;
  reweigh();
}

void PatternOptimizer::clear_weight() {
  if (weight_q_.empty()) return;
  end_stage();
  weight_q_.clear();
  weight_scale_ = 1.0;
  reweigh();
}

Image PatternOptimizer::weight() const {
  if (weight_q_.empty()) return {};
  Image w(width_, height_, 1);
  for (std::size_t i = 0; i < weight_q_.size(); ++i) w.pixels[i] = float(double(weight_q_[i]) * weight_scale_);
  return w;
}

void PatternOptimizer::weigh_shadow(int y0, int y1) {
  // The guide's shadow D(I) = 1 - V (weighted: W (1 - V)) and the weights, as local prefix
  // sums per 16-px tile, for the tiles of rows [y0, y1) (y0 a multiple of kTile).
  const bool weighted = has_weight();
  for (int ty = y0; ty < y1; ty += kTile) {
    for (int tx = 0; tx < width_; tx += kTile) {
      const EvaluationCell r{tx, ty, std::min(tx + kTile, width_), std::min(ty + kTile, height_)};
      if (!weighted) {
        local_prefix(loc_shadow_.data(), width_, r, [&](std::size_t i) { return std::uint32_t(kOne - guide_q_[i]); });
        continue;
      }
      local_prefix(loc_shadow_.data(), width_, r,
                   [&](std::size_t i) { return std::uint32_t(weight_q_[i]) * (kOne - guide_q_[i]); });
      local_prefix(loc_weight_.data(), width_, r, [&](std::size_t i) { return std::uint16_t(weight_q_[i]); });
    }
  }
}

void PatternOptimizer::reweigh() {
  // A new weight map (or none): its total now; the shadow's and the weights' prefix sums and
  // the cells' tables are made again by the next build() (an empty cells' table says so).
  weight_total_ = 0;
  for (std::uint8_t w : weight_q_) weight_total_ += w;
  loc_weight_.clear();
  loc_cover_.clear();
  loc_soft_.clear();
  set_instances(std::vector<ShapeInstance>(reference_));  // every cost again, with the weights
}

bool PatternOptimizer::centre_inside(const ShapeInstance& s) const {
  const int x = std::clamp(int(std::floor(s.x * width_)), 0, width_ - 1);
  const int y = std::clamp(int(std::floor(s.y * height_)), 0, height_ - 1);
  return region_[std::size_t(y) * width_ + x] != 0;
}

bool PatternOptimizer::coverage_inside(const InstanceCoverage& cov) const {
  const std::size_t sw = std::size_t(width_) + 1;
  for (const Span& span : cov.spans) {
    const std::int32_t* row = outside_prefix_.data() + std::size_t(span.y) * sw;
    if (row[span.x1] != row[span.x0]) return false;
  }
  return true;
}

bool PatternOptimizer::inside_region(const ShapeInstance& instance) const {
  if (region_.empty()) return true;
  if (instance.shape >= shapes_.size()) return false;
  if (!centre_inside(instance)) return false;
  InstanceCoverage cov;
  std::vector<float> scratch;
  record_coverage(shapes_[instance.shape], instance, frame_, cov, scratch);
  return coverage_inside(cov);
}

void PatternOptimizer::update_frozen() {
  // frozen = locked, or (with a region) not inside it. Empty when nothing is frozen for
  // either reason, so that without locks and regions make_candidate runs as it always did.
  if (!region_.empty() && !built_) {  // the region's test needs the reference's coverage
    ready();  // (it ends with update_frozen)
    return;
  }
  const bool any_locked =
      std::any_of(reference_.begin(), reference_.end(), [](const ShapeInstance& s) { return s.locked; });
  if (region_.empty() && !any_locked) {
    frozen_.clear();
    return;
  }
  frozen_.resize(reference_.size());
  for (std::size_t i = 0; i < reference_.size(); ++i) {
    const ShapeInstance& s = reference_[i];
    frozen_[i] = s.locked || (!region_.empty() && !(centre_inside(s) && coverage_inside(reference_cov_[i])));
  }
}

void PatternOptimizer::restrict_candidate(Candidate& c, Worker& w) const {
  // Deletions are of instances that are not frozen, hence inside: they stay.
  auto leaves = [&](const ShapeInstance& s) {
    if (!centre_inside(s)) return true;
    record_coverage(shapes_[s.shape], s, frame_, w.coverage, w.scratch);
    return !coverage_inside(w.coverage);
  };
  c.modified.erase(std::remove_if(c.modified.begin(), c.modified.end(), [&](const auto& m) { return leaves(m.second); }),
                   c.modified.end());
  c.created.erase(std::remove_if(c.created.begin(), c.created.end(), leaves), c.created.end());
}

double PatternOptimizer::z_in_region() const {
  if (region_.empty()) return z();
  ready();
  std::uint64_t cost = 0, n = 0;
  if (soft()) {
    std::vector<const std::int32_t*> blurs;
    for (const SoftLayer& layer : soft_layers_) blurs.push_back(layer.blur.data());
    for (std::size_t i = 0; i < counts_.size(); ++i) {
      if (!region_[i]) continue;
      cost += soft_pixel_cost(i, blurs.data());  // weighted with weights
      n += weight_q_.empty() ? 1 : weight_q_[i];
    }
    return n == 0 ? 0.0 : double(cost) / (double(kSoftOne) * double(n));
  }
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    if (!region_[i]) continue;
    const std::uint64_t w = weight_q_.empty() ? 1 : weight_q_[i];
    cost += w * (counts_[i] ? guide_q_[i] : kOne - guide_q_[i]);
    n += w;
  }
  return n == 0 ? 0.0 : double(cost) / (double(kOne) * double(n));
}

CandidateChanges PatternOptimizer::propose(std::size_t k) {
  build();
  if (!cells_valid_) compute_cells();
  Candidate c;
  make_candidate(k, c);
  if (has_region()) {
    Worker w;
    restrict_candidate(c, w);
  }
  return c;
}

PatternOptimizer::~PatternOptimizer() = default;

double PatternOptimizer::z() const {
  if (coarse_) return coarse_->z();
  ready();
  return double(cost_) / ((soft() ? double(kSoftOne) : double(kOne)) * weight_sum());
}

double PatternOptimizer::elapsed_s() const { return start_ns_ < 0 ? 0.0 : double(now_ns() - start_ns_) * 1e-9; }

EvaluationCell PatternOptimizer::soft_rect(std::uint32_t tile) const {
  const int tx = int(tile % std::uint32_t(soft_tiles_x_)), ty = int(tile / std::uint32_t(soft_tiles_x_));
  return {tx * kSoftTile, ty * kSoftTile, std::min((tx + 1) * kSoftTile, width_), std::min((ty + 1) * kSoftTile, height_)};
}

EvaluationCell PatternOptimizer::tile_rect(std::uint32_t tile) const {
  const int tx = int(tile % std::uint32_t(tiles_.tiles_x())), ty = int(tile / std::uint32_t(tiles_.tiles_x()));
  return {tx * kTile, ty * kTile, std::min((tx + 1) * kTile, width_), std::min((ty + 1) * kTile, height_)};
}

void PatternOptimizer::copy_tile(const std::uint16_t* from, std::uint16_t* to, std::uint32_t tile) const {
  const EvaluationCell r = tile_rect(tile);
  for (int y = r.y0; y < r.y1; ++y) {
    const std::size_t o = std::size_t(y) * width_;
    std::copy(from + o + r.x0, from + o + r.x1, to + o + r.x0);
  }
}

std::uint64_t PatternOptimizer::tile_cost(const std::uint16_t* counts, std::uint32_t tile) const {
  const EvaluationCell r = tile_rect(tile);
  std::uint32_t cost = 0;  // weighted too: at most 256 * 65535 * kWeightLevels (the static_assert above)
  if (!weight_q_.empty()) {
    for (int y = r.y0; y < r.y1; ++y) {
      const std::size_t o = std::size_t(y) * width_;
      const std::uint16_t* c = counts + o;
      const std::uint16_t* g = guide_q_.data() + o;
      const std::uint8_t* w = weight_q_.data() + o;
      for (int x = r.x0; x < r.x1; ++x) cost += std::uint32_t(w[x]) * (c[x] ? std::uint32_t(g[x]) : kOne - g[x]);
    }
    return cost;
  }
  for (int y = r.y0; y < r.y1; ++y) {
    const std::uint16_t* c = counts + std::size_t(y) * width_;
    const std::uint16_t* g = guide_q_.data() + std::size_t(y) * width_;
    for (int x = r.x0; x < r.x1; ++x) {
      // Covered: V' = 0, |V - 0| = V. Uncovered: V' = 1, |V - 1| = 1 - V.
      const std::uint32_t v = g[x];
      cost += c[x] ? v : kOne - v;
    }
  }
  return cost;
}

EvaluationCell PatternOptimizer::instance_cell(const ShapeInstance& inst) const {
  const int cx = int(std::lround(inst.x * width_ - 0.5 * cell_px_));
  const int cy = int(std::lround(inst.y * height_ - 0.5 * cell_px_));
  EvaluationCell c{std::max(0, cx), std::max(0, cy), std::min(width_, cx + cell_px_), std::min(height_, cy + cell_px_)};
  if (c.x1 <= c.x0 || c.y1 <= c.y0) c = {};  // centre pushed outside (cannot happen: centres are clamped)
  return c;
}

double PatternOptimizer::g_of(const EvaluationCell& c) const {
  // Weighted: n = sum W over the cell, the sums below weighted (weigh_shadow, cells_fill).
  const std::int64_t n = weight_q_.empty() ? std::int64_t(c.pixels()) : local_sum(loc_weight_.data(), width_, c.x0, c.y0, c.x1, c.y1);
  if (n <= 0) return 0.0;
  const std::int64_t shadow = local_sum(loc_shadow_.data(), width_, c.x0, c.y0, c.x1, c.y1);  // sum D(I), quantised
  const std::int64_t cover = soft() ? local_sum(loc_soft_.data(), width_, c.x0, c.y0, c.x1, c.y1)
                                    : local_sum(loc_cover_.data(), width_, c.x0, c.y0, c.x1, c.y1) *
                                          std::int64_t(kOne);  // sum D(I'), quantised
  return double(shadow - cover) / (double(kOne) * double(n));
}

bool PatternOptimizer::pending_in(int x0, int y0, int x1, int y1) const {
  // Whether the pixel rectangle [x0, x1) x [y0, y1) meets a pending tile (pending_sat_).
  if (x1 <= x0 || y1 <= y0) return false;
  const std::size_t sw = std::size_t(pending_.tiles_x()) + 1;
  const std::size_t a = std::size_t(x0 / kTile), b = std::size_t((x1 - 1) / kTile) + 1;
  const std::size_t c = std::size_t(y0 / kTile), d = std::size_t((y1 - 1) / kTile) + 1;
  return pending_sat_[d * sw + b] - pending_sat_[c * sw + b] - pending_sat_[d * sw + a] + pending_sat_[c * sw + a] > 0;
}

bool PatternOptimizer::cells_fill(const std::vector<std::uint32_t>& tiles, bool all) {
  // The local prefix sums of the reference (coverage or soft shadow; the error when aiming)
  // over the given 16-px tiles (all: every tile), in parallel; false when a stop came first.
  const bool aiming = merging() && !soft();
  const std::size_t count = all ? std::size_t(tiles_.tiles_x()) * tiles_.tiles_y() : tiles.size();
  const std::uint16_t* c = counts_.data();
  const std::uint16_t* g = guide_q_.data();
  const std::uint16_t* d = soft_shadow_.data();
  const std::uint8_t* wq = weight_q_.empty() ? nullptr : weight_q_.data();  // weighted: each value times w
  constexpr std::size_t kChunk = 256;
  pool_.parallel_for((count + kChunk - 1) / kChunk, [&](std::size_t b, int) {
    if (stopping()) return;
    for (std::size_t j = b * kChunk; j < std::min(count, (b + 1) * kChunk); ++j) {
      const EvaluationCell r = tile_rect(all ? std::uint32_t(j) : tiles[j]);
      if (wq) {
        if (soft()) {
          local_prefix(loc_soft_.data(), width_, r, [&](std::size_t i) { return std::uint32_t(wq[i]) * d[i]; });
        } else {
          local_prefix(loc_cover_.data(), width_, r, [&](std::size_t i) { return std::uint16_t(c[i] ? wq[i] : 0); });
        }
        if (aiming) {
          local_prefix(loc_err_.data(), width_, r,
                       [&](std::size_t i) { return std::uint32_t(wq[i]) * (c[i] ? std::uint32_t(g[i]) : kOne - g[i]); });
        }
        continue;
      }
      if (soft()) {
        local_prefix(loc_soft_.data(), width_, r, [&](std::size_t i) { return std::uint32_t(d[i]); });
      } else {
        local_prefix(loc_cover_.data(), width_, r, [&](std::size_t i) { return std::uint16_t(c[i] ? 1 : 0); });
      }
      if (aiming) {
        local_prefix(loc_err_.data(), width_, r, [&](std::size_t i) { return std::uint32_t(c[i] ? g[i] : kOne - g[i]); });
      }
    }
  });
  return !stopping();
}

void PatternOptimizer::compute_cells() {
  // The first time (and after set_instances) every tile's sums and every cell; after an
  // accept only the tiles it changed (pending_) and the cells that meet them, and the
  // instances it moved or made (instance_stale_): the same integers, so the same g, as a
  // full recompute (docs/algorithms.md §1). A stop (stopping()) gives up: the cells stay
  // invalid and what is pending stays so (every step here can be redone), so the next
  // iteration finishes the same work.
  const bool aiming = merging() && !soft();
  const std::size_t n = std::size_t(width_) * height_;
  const bool full = cells_full_;
  if (full) {
    if (soft()) {
      loc_soft_.resize(n);
    } else {
      loc_cover_.resize(n);
    }
    if (aiming) loc_err_.resize(n);
  }
  if (!cells_fill(pending_.tiles(), full)) return;
  // Which tiles are pending, as a summed-area table over the tile grid.
  const int tx = pending_.tiles_x(), ty = pending_.tiles_y();
  const std::size_t sw = std::size_t(tx) + 1;
  if (!full) {
    pending_sat_.assign(sw * std::size_t(ty + 1), 0);
    for (std::uint32_t t : pending_.tiles()) pending_sat_[(t / std::uint32_t(tx) + 1) * sw + t % std::uint32_t(tx) + 1] = 1;
    for (int y = 1; y <= ty; ++y) {
      std::int32_t row = 0;
      for (std::size_t x = 1; x < sw; ++x) {
        row += pending_sat_[std::size_t(y) * sw + x];
        pending_sat_[std::size_t(y) * sw + x] = pending_sat_[std::size_t(y - 1) * sw + x] + row;
      }
    }
  }
  if (full) {
    lattice_g_.resize(lattice_.size());
    instance_g_.resize(reference_.size());
    if (aiming) instance_err_.resize(reference_.size());
    instance_stale_.assign(reference_.size(), 1);
  }
  auto err_of = [&](const InstanceCoverage& cov) {
    std::int64_t e = 0;
    for (int q = 0; q < cov.box_count; ++q) {
      const auto& box = cov.boxes[std::size_t(q)];
      e += local_sum(loc_err_.data(), width_, box.x0, box.y0, box.x1 + 1, box.y1 + 1);
    }
    return double(e);
  };
  auto err_pending = [&](const InstanceCoverage& cov) {
    for (int q = 0; q < cov.box_count; ++q) {
      const auto& box = cov.boxes[std::size_t(q)];
      if (pending_in(box.x0, box.y0, box.x1 + 1, box.y1 + 1)) return true;
    }
    return false;
  };
  constexpr std::size_t kChunk = 4096;
  const std::size_t nl = (lattice_.size() + kChunk - 1) / kChunk, ni = (reference_.size() + kChunk - 1) / kChunk;
  pool_.parallel_for(nl + ni, [&](std::size_t b, int) {
    if (stopping()) return;
    if (b < nl) {
      for (std::size_t i = b * kChunk; i < std::min(lattice_.size(), (b + 1) * kChunk); ++i) {
        const EvaluationCell& c = lattice_[i];
        if (full || pending_in(c.x0, c.y0, c.x1, c.y1)) lattice_g_[i] = g_of(c);
      }
    } else {
      b -= nl;
      for (std::size_t i = b * kChunk; i < std::min(reference_.size(), (b + 1) * kChunk); ++i) {
        const bool stale = full || instance_stale_[i];
        const EvaluationCell c = instance_cell(reference_[i]);
        if (stale || pending_in(c.x0, c.y0, c.x1, c.y1)) instance_g_[i] = g_of(c);
        if (aiming && (stale || err_pending(reference_cov_[i]))) instance_err_[i] = err_of(reference_cov_[i]);
      }
    }
  });
  if (stopping()) return;
  if (aiming) {  // aiming: each instance's error, |V - V'| summed over its pixel boxes
    double total = 0;  // in order: the same double for any thread count
    for (double e : instance_err_) total += e;
    err_mean_ = reference_.empty() ? 0.0 : total / double(reference_.size());
  }
  std::fill(instance_stale_.begin(), instance_stale_.end(), std::uint8_t(0));
  pending_.clear();
  cells_full_ = false;
  cells_valid_ = true;
  ++cell_computations_;
}

std::pair<std::vector<double>, std::vector<double>> PatternOptimizer::cells_from_scratch() const {
  ready();
  // The sequential recurrences over the whole frame, as compute_cells was first written.
  const std::size_t sw = std::size_t(width_) + 1;
  std::vector<std::int64_t> sat(sw * std::size_t(height_ + 1), 0), sat_shadow(sat.size(), 0), sat_w(sat.size(), 0);
  for (int y = 0; y < height_; ++y) {
    std::int64_t row = 0, row_shadow = 0, row_w = 0;
    for (int x = 0; x < width_; ++x) {
      const std::size_t i = std::size_t(y) * width_ + x;
      const std::int64_t w = weight_q_.empty() ? 1 : std::int64_t(weight_q_[i]);
      row += w * (soft() ? std::int64_t(soft_shadow_[i]) : (counts_[i] ? std::int64_t(kOne) : 0));
      row_shadow += w * (kOne - guide_q_[i]);
      row_w += w;
      sat[std::size_t(y + 1) * sw + x + 1] = sat[std::size_t(y) * sw + x + 1] + row;
      sat_shadow[std::size_t(y + 1) * sw + x + 1] = sat_shadow[std::size_t(y) * sw + x + 1] + row_shadow;
      sat_w[std::size_t(y + 1) * sw + x + 1] = sat_w[std::size_t(y) * sw + x + 1] + row_w;
    }
  }
  auto g = [&](const EvaluationCell& c) {
    if (c.pixels() <= 0) return 0.0;
    auto sum = [&](const auto& t) {
      return std::int64_t(t[c.y1 * sw + c.x1]) - std::int64_t(t[c.y0 * sw + c.x1]) - std::int64_t(t[c.y1 * sw + c.x0]) +
             std::int64_t(t[c.y0 * sw + c.x0]);
    };
    const std::int64_t n = sum(sat_w);
    if (n <= 0) return 0.0;
    return double(sum(sat_shadow) - sum(sat)) / (double(kOne) * double(n));
  };
  std::pair<std::vector<double>, std::vector<double>> out;
  for (const EvaluationCell& c : lattice_) out.first.push_back(g(c));
  for (const ShapeInstance& s : reference_) out.second.push_back(g(instance_cell(s)));
  return out;
}

const std::vector<double>& PatternOptimizer::lattice_g() {
  build();
  if (!cells_valid_) compute_cells();
  return lattice_g_;
}

const std::vector<double>& PatternOptimizer::instance_g() {
  build();
  if (!cells_valid_) compute_cells();
  return instance_g_;
}

ShapeInstance PatternOptimizer::random_instance(Rng& rng, double px0, double py0, double px1, double py1) const {
  ShapeInstance s;
  s.shape = shapes_.size() > 1 ? std::uint32_t(rng.uniform_int(shapes_.size())) : 0;
  s.x = rng.uniform(px0, px1) / width_;
  s.y = rng.uniform(py0, py1) / height_;
  s.rot_z = rng.uniform(-180.0, 180.0);
  s.rot_x = rng.uniform(-params_.tilt_max, params_.tilt_max);
  s.rot_y = rng.uniform(-params_.tilt_max, params_.tilt_max);
  s.scale = rng.uniform(params_.scale_min, params_.scale_max);
  return s;
}

void PatternOptimizer::perturb(Rng& rng, ShapeInstance& s) const {
  const double t = params_.perturb_translate;
  s.x = std::clamp(s.x + t * rng.normal(), 0.0, 1.0);
  s.y = std::clamp(s.y + t * double(width_) / height_ * rng.normal(), 0.0, 1.0);
  s.rot_z += params_.perturb_rotate * rng.normal();
  s.rot_z -= 360.0 * std::floor((s.rot_z + 180.0) / 360.0);  // back into [-180, 180)
  s.rot_x = std::clamp(s.rot_x + params_.perturb_tilt * rng.normal(), -params_.tilt_max, params_.tilt_max);
  s.rot_y = std::clamp(s.rot_y + params_.perturb_tilt * rng.normal(), -params_.tilt_max, params_.tilt_max);
}

void PatternOptimizer::make_candidate(std::size_t k, Candidate& c) const {
  c.clear();
  Rng rng(params_.seed, std::uint64_t(iteration_) + 1, k);
  const PatternParams& p = params_;
  for (std::size_t i = 0; i < reference_.size(); ++i) {
    if (i % poll_instances_ == 0 && stopping()) return;
    if (!frozen_.empty() && frozen_[i]) continue;  // locked or outside the region: no draw, no change
    const double g = instance_g_[i];
    if (g < p.lambda_delete) {
      if (rng.uniform() < delete_probability(g, p.lambda_delete)) {
        c.deleted.push_back(std::uint32_t(i));
        continue;
      }
    }
    ShapeInstance s = reference_[i];
    bool changed = false;
    const bool flagged = g < p.lambda_reduce || g > p.lambda_increase;
    if (flagged && (p.adjust_fraction >= 1.0 || rng.uniform() < p.adjust_fraction)) {
      const double step = p.scale_step * rng.uniform();
      s.scale = g < p.lambda_reduce ? std::max(p.scale_min, s.scale - step) : std::min(p.scale_max, s.scale + step);
      changed = true;
    }
    double pf = p.perturb_fraction;  // aimed (merging, sharp): by the instance's error, the same mean
    if (!instance_err_.empty() && err_mean_ > 0.0 && pf < 1.0) {
      pf = std::min(1.0, pf * (instance_err_[i] + kAimFloor * err_mean_) / ((1.0 + kAimFloor) * err_mean_));
    }
    if (p.perturb_fraction > 0.0 && (pf >= 1.0 || rng.uniform() < pf)) {
      perturb(rng, s);
      if (soft_layers_.size() > 1 && rng.uniform() < kLayerMoveProbability) {  // soft: to another layer
        int l = int(rng.uniform_int(soft_layers_.size() - 1));
        if (l >= s.layer) ++l;
        s.layer = l;
      }
      changed = true;
    }
    if (changed) c.modified.emplace_back(std::uint32_t(i), s);
  }
  for (std::size_t j = 0; j < lattice_.size(); ++j) {
    if (j % poll_instances_ == 0 && stopping()) return;
    const double g = lattice_g_[j];
    if (g > p.lambda_create) {
      EvaluationCell cell = lattice_[j];
      if (!region_.empty()) {  // centres only within the region's bounding box
        cell = {std::max(cell.x0, region_box_.x0), std::max(cell.y0, region_box_.y0), std::min(cell.x1, region_box_.x1),
                std::min(cell.y1, region_box_.y1)};
        if (cell.x1 <= cell.x0 || cell.y1 <= cell.y0) continue;
      }
      if (rng.uniform() < create_probability(g, p.lambda_create)) {
        c.created.push_back(random_instance(rng, cell.x0, cell.y0, cell.x1, cell.y1));
        if (soft()) c.created.back().layer = soft_shares_->draw(rng);
      }
    }
  }
}

void PatternOptimizer::evaluate_candidate(Candidate& c, Worker& w) const {
  c.sharp_scored = soft() && reference_.empty();
  // A stop (stopping()) breaks off between changes; the worker's copies are then restored
  // from the tiles marked so far and the candidate is left unscored (the iteration is abandoned).
  std::size_t polled = 0;
  bool cut = false;
  auto poll = [&] { return cut || (++polled % poll_changes_ == 0 && (cut = stopping())); };
  if (soft() && !c.sharp_scored) {
    const bool parts = merging();
    soft_apply(c, w, parts);
    if (stop_.load(std::memory_order_relaxed)) {
      if (parts) {
        for (std::uint32_t t : w.touched) w.soft_owner[t] = -1;
      }
      soft_restore(w);
      return;
    }
    if (parts) w.make_parts(c, w.soft_owner);
    std::int64_t delta = 0;
    for (std::uint32_t t : w.soft_dirty.tiles()) {
      const std::int64_t d = std::int64_t(soft_tile_cost(w.blurs.data(), t)) - std::int64_t(soft_tile_cost_[t]);
      if (parts) c.parts[w.part(t, w.soft_owner)].delta += d;  // every re-scored tile is some change's grown tile
      delta += d;
    }
    if (parts) {
      for (std::uint32_t t : w.touched) w.soft_owner[t] = -1;
    }
    soft_restore(w);
    c.cost = std::uint64_t(std::int64_t(cost_) + delta);
    return;
  }
  std::uint16_t* counts = w.counts.data();
  if (!merging()) {
    for (std::uint32_t i : c.deleted) {
      if (poll()) break;
      apply_coverage(reference_cov_[i], -1, counts, width_, &w.dirty);
    }
    for (const auto& [i, s] : c.modified) {
      if (poll()) break;
      apply_coverage(reference_cov_[i], -1, counts, width_, &w.dirty);
      rasterize_instance(shapes_[s.shape], s, frame_, +1, counts, &w.dirty, w.scratch);
    }
    for (const ShapeInstance& s : c.created) {
      if (poll()) break;
      rasterize_instance(shapes_[s.shape], s, frame_, +1, counts, &w.dirty, w.scratch);
    }
    std::int64_t delta = 0;
    for (std::uint32_t t : w.dirty.tiles()) {
      if (!cut) delta += std::int64_t(tile_cost(counts, t)) - std::int64_t(tile_cost_[t]);
      copy_tile(counts_.data(), counts, t);  // the worker's copy equals the reference again
    }
    w.dirty.clear();
    c.cost = std::uint64_t(std::int64_t(sharp_cost_) + delta);
    return;
  }
  // Merging: each change's tiles join it to the changes that touched them before (union-find).
  w.parent.resize(c.changes());
  w.touched.clear();
  std::uint32_t j = 0;
  auto join = [&] {
    w.join(j++, w.change.tiles(), w.owner);
    w.change.clear();
  };
  for (std::uint32_t i : c.deleted) {
    if (poll()) break;
    apply_coverage(reference_cov_[i], -1, counts, width_, &w.change);
    join();
  }
  for (const auto& [i, s] : c.modified) {
    if (poll()) break;
    apply_coverage(reference_cov_[i], -1, counts, width_, &w.change);
    rasterize_instance(shapes_[s.shape], s, frame_, +1, counts, &w.change, w.scratch);
    join();
  }
  for (const ShapeInstance& s : c.created) {
    if (poll()) break;
    rasterize_instance(shapes_[s.shape], s, frame_, +1, counts, &w.change, w.scratch);
    join();
  }
  if (cut) {  // the changes joined so far touched exactly w.touched
    for (std::uint32_t t : w.touched) {
      copy_tile(counts_.data(), counts, t);
      w.owner[t] = -1;
    }
    return;
  }
  w.make_parts(c, w.owner);
  std::int64_t delta = 0;
  for (std::uint32_t t : w.touched) {
    const std::int64_t d = std::int64_t(tile_cost(counts, t)) - std::int64_t(tile_cost_[t]);
    c.parts[w.part(t, w.owner)].delta += d;
    delta += d;
    copy_tile(counts_.data(), counts, t);  // the worker's copy equals the reference again
  }
  for (std::uint32_t t : w.touched) w.owner[t] = -1;
  c.cost = std::uint64_t(std::int64_t(sharp_cost_) + delta);
}

void PatternOptimizer::merge_parts(std::size_t best) {
  // The improving parts of the best candidate, then every other candidate's improving parts,
  // best first (ties: candidate, then part order), each taken when none of its tiles and
  // instances is taken yet: disjoint tiles, so their deltas add up exactly, and the merge is
  // never worse than the best candidate (whose worsening parts it leaves out).
  struct Entry {
    std::int64_t delta;
    std::uint32_t k, part;
  };
  std::vector<Entry> entries;
  for (std::uint32_t k = 0; k < candidates_.size(); ++k) {
    const Candidate& c = *candidates_[k];
    for (std::uint32_t p = 0; p < c.parts.size(); ++p) {
      if (c.parts[p].delta < 0) entries.push_back({c.parts[p].delta, k, p});
    }
  }
  std::sort(entries.begin(), entries.end(), [best](const Entry& a, const Entry& b) {
    if ((a.k == best) != (b.k == best)) return a.k == best;
    return a.delta != b.delta ? a.delta < b.delta : a.k != b.k ? a.k < b.k : a.part < b.part;
  });
  const bool sharp = !soft() || candidates_[best]->sharp_scored;  // the parts' tiles: 16-px, or the soft grid
  taken_tiles_.assign(sharp ? tile_cost_.size() : soft_tile_cost_.size(), 0);
  taken_instances_.assign(reference_.size(), 0);
  Candidate& m = *merged_;
  m.clear();
  std::int64_t delta = 0;
  std::size_t polled = 0;
  for (const Entry& e : entries) {
    if (++polled % poll_parts_ == 0 && stopping()) return;  // merged_ is scratch: step() abandons the iteration
    const Candidate& c = *candidates_[e.k];
    const Candidate::Part& part = c.parts[e.part];
    const std::size_t nd = c.deleted.size(), nm = c.modified.size();
    auto instance_of = [&](std::uint32_t j) -> std::int64_t {
      return j < nd ? std::int64_t(c.deleted[j]) : j < nd + nm ? std::int64_t(c.modified[j - nd].first) : -1;
    };
    bool free = true;
    for (std::uint32_t t = part.tile_begin; t < part.tile_end && free; ++t) free = !taken_tiles_[c.part_tiles[t]];
    for (std::uint32_t q = part.change_begin; q < part.change_end && free; ++q) {
      const std::int64_t i = instance_of(c.part_changes[q]);
      if (i >= 0 && taken_instances_[std::size_t(i)]) free = false;
    }
    if (!free) continue;
    for (std::uint32_t t = part.tile_begin; t < part.tile_end; ++t) taken_tiles_[c.part_tiles[t]] = 1;
    for (std::uint32_t q = part.change_begin; q < part.change_end; ++q) {
      const std::uint32_t j = c.part_changes[q];
      const std::int64_t i = instance_of(j);
      if (i >= 0) taken_instances_[std::size_t(i)] = 1;
      if (j < nd) {
        m.deleted.push_back(c.deleted[j]);
      } else if (j < nd + nm) {
        m.modified.push_back(c.modified[j - nd]);
      } else {
        m.created.push_back(c.created[j - nd - nm]);
      }
    }
    delta += part.delta;
  }
  std::sort(m.deleted.begin(), m.deleted.end());
  std::sort(m.modified.begin(), m.modified.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  m.cost = std::uint64_t(std::int64_t(sharp ? sharp_cost_ : cost_) + delta);
  m.sharp_scored = candidates_[best]->sharp_scored;
}

bool PatternOptimizer::prepare_accept(const Candidate& c) {
  // The accept's coverage of its new placements (modified, then created), recorded in
  // parallel before anything changes; false when a stop came first (the iteration is then
  // abandoned: nothing of the state changed).
  const std::size_t nm = c.modified.size(), n = nm + c.created.size();
  accept_cov_.resize(n);
  constexpr std::size_t kChunk = 16;
  pool_.parallel_for((n + kChunk - 1) / kChunk, [&](std::size_t b, int worker) {
    if (stopping()) return;
    std::vector<float>& scratch = workers_[std::size_t(worker)]->scratch;
    for (std::size_t j = b * kChunk; j < std::min(n, (b + 1) * kChunk); ++j) {
      const ShapeInstance& s = j < nm ? c.modified[j].second : c.created[j - nm];
      record_coverage(shapes_[s.shape], s, frame_, accept_cov_[j], scratch);
    }
  });
  if (stopping()) return false;
  if (soft()) {
    // The soft objective's changes to the layers' counts and blurs, made in worker 0's copy
    // (equal to the reference), polled: a stop puts its tiles back (accept() copies them).
    Worker& w0 = *workers_[0];
    soft_apply(c, w0);
    if (stopping()) {
      soft_restore(w0);
      return false;
    }
  }
  return true;
}

void PatternOptimizer::accept(const Candidate& c) {
  std::uint16_t* counts = counts_.data();
  tiles_.clear();
  if (soft()) {  // made in worker 0's copy by prepare_accept, copied into the reference and the others
    Worker& w0 = *workers_[0];
    for (std::size_t l = 0; l < soft_layers_.size(); ++l) {
      for (std::uint32_t t : w0.layer_dirty[l].tiles()) {
        const EvaluationCell r = soft_rect(t);
        copy_rect(w0.layer_counts[l].data(), soft_layers_[l].counts.data(), width_, r.x0, r.y0, r.x1, r.y1);
        for (std::size_t k = 1; k < workers_.size(); ++k) {
          copy_rect(w0.layer_counts[l].data(), workers_[k]->layer_counts[l].data(), width_, r.x0, r.y0, r.x1, r.y1);
        }
      }
      w0.layer_dirty[l].clear();
    }
    for (std::size_t l = 0; l < soft_layers_.size(); ++l) {
      for (std::uint32_t t : w0.blur_dirty[l].tiles()) {
        const EvaluationCell r = soft_rect(t);
        copy_rect(w0.layer_blur[l].data(), soft_layers_[l].blur.data(), width_, r.x0, r.y0, r.x1, r.y1);
        for (std::size_t k = 1; k < workers_.size(); ++k) {
          copy_rect(w0.layer_blur[l].data(), workers_[k]->layer_blur[l].data(), width_, r.x0, r.y0, r.x1, r.y1);
        }
      }
      w0.blur_dirty[l].clear();
    }
    for (std::uint32_t t : w0.soft_dirty.tiles()) {
      const std::uint64_t cost = soft_tile_cost(w0.blurs.data(), t);
      cost_ = cost_ - soft_tile_cost_[t] + cost;
      soft_tile_cost_[t] = cost;
      soft_shade(t);
      const EvaluationCell r = soft_rect(t);
      pending_.mark(r.x0, r.y0, r.x1 - 1, r.y1 - 1);  // the soft shadow changed there
    }
    w0.soft_dirty.clear();
  }
  // The new reference: survivors in order (modified in place), then the created ones;
  // each with its coverage (kept for survivors, recorded for new placements).
  std::vector<ShapeInstance> next;
  std::vector<InstanceCoverage> next_cov;
  const std::size_t size = reference_.size() - c.deleted.size() + c.created.size();
  next.reserve(size);
  next_cov.reserve(size);
  // The instances' cell values move with them (compute_cells updates only the stale ones
  // and those whose cells meet a changed tile).
  const bool keep = !cells_full_, aiming = keep && merging() && !soft();
  std::vector<double> next_g, next_err;
  std::vector<std::uint8_t> next_stale;
  if (keep) {
    next_g.reserve(size);
    next_stale.reserve(size);
    if (aiming) next_err.reserve(size);
  }
  auto carry = [&](std::size_t i) {  // i: a survivor's old index, or size_t(-1) for a new placement
    if (!keep) return;
    const bool fresh = i == std::size_t(-1);
    next_g.push_back(fresh ? 0.0 : instance_g_[i]);
    next_stale.push_back(fresh ? 1 : instance_stale_[i]);
    if (aiming) next_err.push_back(fresh ? 0.0 : instance_err_[i]);
  };
  std::size_t d = 0, m = 0;
  for (std::size_t i = 0; i < reference_.size(); ++i) {
    if (d < c.deleted.size() && c.deleted[d] == i) {
      ++d;
      apply_coverage(reference_cov_[i], -1, counts, width_, &tiles_);
      continue;
    }
    if (m < c.modified.size() && c.modified[m].first == i) {
      const ShapeInstance& s = c.modified[m++].second;
      apply_coverage(reference_cov_[i], -1, counts, width_, &tiles_);
      next.push_back(s);
      next_cov.push_back(std::move(accept_cov_[m - 1]));  // prepare_accept's
      apply_coverage(next_cov.back(), +1, counts, width_, &tiles_);
      carry(std::size_t(-1));
    } else {
      next.push_back(reference_[i]);
      next_cov.push_back(std::move(reference_cov_[i]));
      carry(i);
    }
  }
  for (std::size_t j = 0; j < c.created.size(); ++j) {
    next.push_back(c.created[j]);
    next_cov.push_back(std::move(accept_cov_[c.modified.size() + j]));
    apply_coverage(next_cov.back(), +1, counts, width_, &tiles_);
    carry(std::size_t(-1));
  }
  // (Counts are added modulo 2^16, so the order of removals and additions does not matter.)
  // The sharp cost is kept with the soft objective too (it scores an empty reference's candidates).
  // Each changed tile's cost and the workers' copies, in parallel over the tiles (the cost's
  // integer sum is the same in any order).
  const std::vector<std::uint32_t>& changed = tiles_.tiles();
  constexpr std::size_t kTiles = 64;
  std::vector<std::int64_t> deltas((changed.size() + kTiles - 1) / kTiles, 0);
  pool_.parallel_for(deltas.size(), [&](std::size_t b, int) {
    for (std::size_t j = b * kTiles; j < std::min(changed.size(), (b + 1) * kTiles); ++j) {
      const std::uint32_t t = changed[j];
      const auto cost = std::uint32_t(tile_cost(counts, t));
      deltas[b] += std::int64_t(cost) - std::int64_t(tile_cost_[t]);
      tile_cost_[t] = cost;
      for (auto& w : workers_) copy_tile(counts, w->counts.data(), t);
    }
  });
  for (std::int64_t delta : deltas) sharp_cost_ = std::uint64_t(std::int64_t(sharp_cost_) + delta);
  if (!soft()) {  // the coverage (and its error) changed there
    for (std::uint32_t t : changed) {
      const EvaluationCell r = tile_rect(t);
      pending_.mark(r.x0, r.y0, r.x1 - 1, r.y1 - 1);
    }
  }
  if (!soft()) cost_ = sharp_cost_;
  CHIARO_CHECK_OP(c.sharp_scored || !soft() ? sharp_cost_ : cost_, ==, c.cost);
  reference_ = std::move(next);
  reference_cov_ = std::move(next_cov);
  if (keep) {
    instance_g_ = std::move(next_g);
    instance_stale_ = std::move(next_stale);
    if (aiming) instance_err_ = std::move(next_err);
  }
  cells_valid_ = false;
  update_frozen();
}

void PatternOptimizer::set_stop_hook(std::function<void()> hook, std::size_t every) {
  stop_hook_ = std::move(hook);
  hook_every_ = every;
  if (coarse_) coarse_->set_stop_hook(stop_hook_, every);
  poll_changes_ = every > 0 ? every : kPollChanges;
  poll_parts_ = every > 0 ? every : kPollParts;
}

bool PatternOptimizer::stopping() const {
  if (stop_.load(std::memory_order_relaxed)) return true;
  if (stop_token_ == nullptr && stop_deadline_ns_ == std::numeric_limits<std::int64_t>::max()) return false;
  if (stop_hook_) stop_hook_();
  if ((stop_token_ != nullptr && stop_token_->requested()) || now_ns() >= stop_deadline_ns_) {
    stop_.store(true, std::memory_order_relaxed);
    return true;
  }
  return false;
}

// The stop request that stopping() polls, for one iteration (step_here) or run()'s z check:
// set on construction, cleared on every way out (or before, by clear()).
struct PatternOptimizer::StopRequest {
  PatternOptimizer& o;
  StopRequest(PatternOptimizer& opt, const CancelToken* token, Clock::time_point deadline) : o(opt) {
    o.stop_token_ = token;
    o.stop_deadline_ns_ =
        deadline == Clock::time_point::max()
            ? std::numeric_limits<std::int64_t>::max()
            : std::chrono::duration_cast<std::chrono::nanoseconds>(deadline.time_since_epoch()).count();
    o.stop_.store(false, std::memory_order_relaxed);
  }
  StopRequest(const StopRequest&) = delete;
  StopRequest& operator=(const StopRequest&) = delete;
  ~StopRequest() { clear(); }
  void clear() {
    o.stop_token_ = nullptr;
    o.stop_deadline_ns_ = std::numeric_limits<std::int64_t>::max();
    o.stop_.store(false, std::memory_order_relaxed);
  }
};

IterationStats PatternOptimizer::step() { return *step(Job{}); }

std::optional<IterationStats> PatternOptimizer::step_here(const Job& job, Clock::time_point deadline) {
  if (start_ns_ < 0) start_ns_ = now_ns();
  // The stop request of this iteration; cleared on every way out (and before the accept).
  StopRequest request(*this, job.cancel, deadline);
  if (stopping()) return std::nullopt;
  if (!build()) return std::nullopt;  // the set-up or a hand-over's: stoppable too
  if (!cells_valid_) compute_cells();
  if (stopping()) return std::nullopt;
  const std::size_t k = candidates_.size();
  pool_.parallel_for(k, [&](std::size_t i, int worker) {
    if (stopping()) return;
    make_candidate(i, *candidates_[i]);
    if (stop_.load(std::memory_order_relaxed)) return;
    if (has_region()) restrict_candidate(*candidates_[i], *workers_[std::size_t(worker)]);
    evaluate_candidate(*candidates_[i], *workers_[std::size_t(worker)]);
  });
  if (stop_.load(std::memory_order_relaxed)) return std::nullopt;  // abandoned: nothing of the state changed
  std::size_t best = 0;
  std::uint64_t lo = std::numeric_limits<std::uint64_t>::max(), hi = 0;
  for (std::size_t i = 0; i < k; ++i) {
    const std::uint64_t c = candidates_[i]->cost;
    if (c < lo) {
      lo = c;
      best = i;
    }
    hi = std::max(hi, c);
  }
  const bool sharp_scored = candidates_[best]->sharp_scored;  // all or none of them
  const double norm = (soft() && !sharp_scored ? double(kSoftOne) : double(kOne)) * weight_sum();
  IterationStats stats;
  stats.z_min = double(lo) / norm;
  stats.z_max = double(hi) / norm;
  // The accept: its new placements' coverage is recorded under the stop request (a stop
  // there abandons the iteration), then the reference is changed (never cut short).
  const Candidate* chosen = nullptr;
  if (merging()) {
    merge_parts(best);
    if (stopping()) return std::nullopt;
    stats.accepted = merged_->cost < (sharp_scored || !soft() ? sharp_cost_ : cost_);
    if (stats.accepted) chosen = merged_.get();
  } else {
    if (stopping()) return std::nullopt;
    stats.accepted = lo < (sharp_scored || !soft() ? sharp_cost_ : cost_);
    if (stats.accepted) chosen = candidates_[best].get();
  }
  if (chosen && !prepare_accept(*chosen)) return std::nullopt;
  request.clear();
  if (chosen) accept(*chosen);
  ++iteration_;
  stats.iteration = iteration_;
  stats.z_reference = z();
  stats.instances = reference_.size();
  stats.elapsed_s = elapsed_s();
  return stats;
}

StopReason PatternOptimizer::run(const std::function<void(const IterationStats&)>& on_iteration, const Job& job) {
  if (start_ns_ < 0) start_ns_ = now_ns();
  double reported = 0.0;  // progress never goes back (the time and iteration shares race)
  auto progress = [&](const IterationStats* stats) {
    if (!job.progress) return;
    double f = 0.0;
    if (params_.max_iterations > 0) f = std::max(f, double(iterations()) / params_.max_iterations);
    if (params_.time_limit > 0.0) f = std::max(f, elapsed_s() / params_.time_limit);
    reported = std::max(reported, std::min(f, 1.0));
    if (stats) {
      char message[96];
      std::snprintf(message, sizeof message, "iteration %d z=%.6f", stats->iteration, stats->z_reference);
      job.report(reported, message);
    } else {
      job.report(1.0, "done");
    }
  };
  // The time limit as a deadline on the steady clock (now_ns's), polled inside iterations.
  const Clock::time_point deadline =
      params_.time_limit > 0.0
          ? Clock::time_point(std::chrono::nanoseconds(start_ns_ + std::llround(params_.time_limit * 1e9)))
          : Clock::time_point::max();
  // An iteration (or the z check) cut off: by the time limit, else by the cancellation.
  auto abandoned = [&] {
    end_stage();
    if (!job.cancelled() || Clock::now() >= deadline) {
      progress(nullptr);
      return StopReason::TimeLimit;
    }
    return StopReason::Interrupted;
  };
  // Coarse to fine: step() runs the stages; run() returns with the full-size reference.
  for (;;) {
    update_stage();
    StopReason stop = StopReason::None;
    if (params_.target_z > 0.0) {
      const std::optional<double> now = polled_z(job, deadline);
      if (!now) return abandoned();
      if (*now < params_.target_z) stop = StopReason::TargetZ;
    }
    if (stop == StopReason::None) {
      if (params_.max_iterations > 0 && iterations() >= params_.max_iterations) {
        stop = StopReason::MaxIterations;
      } else if (params_.time_limit > 0.0 && elapsed_s() >= params_.time_limit) {
        stop = StopReason::TimeLimit;
      } else if (job.cancelled()) {
        end_stage();
        return StopReason::Interrupted;
      }
    }
    if (stop != StopReason::None) {
      end_stage();
      progress(nullptr);
      return stop;
    }
    const std::optional<IterationStats> stats = step(job, deadline);
    if (!stats) return abandoned();
    if (on_iteration) on_iteration(*stats);
    progress(&*stats);
  }
}

std::optional<double> PatternOptimizer::polled_z(const Job& job, Clock::time_point deadline) {
  PatternOptimizer& o = coarse_ ? *coarse_ : *this;  // the stage z() reads
  if (!o.built_) {  // after a hand-over or set_instances: its sums, polled like an iteration's set-up
    StopRequest request(o, job.cancel, deadline);
    o.ready();
    if (!o.built_) return std::nullopt;
  }
  return z();
}

Image PatternOptimizer::reference_mask() const {
  if (coarse_) return render_mask(shapes_, coarse_->instances(), frame_);  // the coarse stage's, at this size
  ready();
  Image mask(width_, height_, 1);
  for (std::size_t i = 0; i < counts_.size(); ++i) mask.pixels[i] = counts_[i] ? 0.0f : 1.0f;
  return mask;
}

void PatternOptimizer::write_reference_mask8(const std::string& path) const {
  // The coverage counts, each pixel 0 (counted: shade) or 255 (light), as reference_mask().
  const auto write = [&](const auto& counts) {
    write_image_rows8(path, width_, height_, 1, [&](int y0, int y1, std::uint8_t* out) {
      const std::size_t i0 = std::size_t(y0) * std::size_t(width_), n = std::size_t(y1 - y0) * std::size_t(width_);
      for (std::size_t i = 0; i < n; ++i) out[i] = counts[i0 + i] ? std::uint8_t(0) : std::uint8_t(255);
    });
  };
  if (coarse_) {  // the coarse stage's, rendered at this size
    write(render_counts(shapes_, coarse_->instances(), frame_));
    return;
  }
  ready();
  write(counts_);
}

Image PatternOptimizer::soft_mask() const {
  if (!soft()) return {};
  ready();
  std::vector<const std::int32_t*> blurs;
  for (const SoftLayer& layer : soft_layers_) blurs.push_back(layer.blur.data());
  Image mask(width_, height_, 1);
  for (std::size_t i = 0; i < mask.pixels.size(); ++i) mask.pixels[i] = float(soft_pixel_value(i, blurs.data()));
  return mask;
}

double PatternOptimizer::z_from_scratch() const {
  ready();
  if (soft()) {
    std::vector<std::vector<std::int32_t>> blur(soft_layers_.size());
    std::vector<const std::int32_t*> blurs;
    for (std::size_t l = 0; l < soft_layers_.size(); ++l) {
      std::vector<ShapeInstance> mine;
      for (const ShapeInstance& s : reference_)
        if (s.layer == int(l)) mine.push_back(s);
      soft_blur(render_counts(shapes_, mine, frame_), soft_layers_[l], blur[l]);
      blurs.push_back(blur[l].data());
    }
    std::uint64_t cost = 0;
    for (std::size_t i = 0; i < guide_q_.size(); ++i) cost += soft_pixel_cost(i, blurs.data());  // weighted with weights
    return double(cost) / (double(kSoftOne) * weight_sum());
  }
  const auto counts = render_counts(shapes_, reference_, frame_);
  std::uint64_t cost = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    cost += (weight_q_.empty() ? 1u : std::uint64_t(weight_q_[i])) * (counts[i] ? guide_q_[i] : kOne - guide_q_[i]);
  }
  return double(cost) / (double(kOne) * weight_sum());
}

}  // namespace chiaro
