#include "chiaro/soften/soften.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "chiaro/core/error.h"
#include "chiaro/core/rng.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/soft_layers.h"
#include "chiaro/soften/kernel.h"

namespace chiaro {

namespace {

// Rng stream of the palette colours (the layers' is kLayerStream, pattern/soft_layers.h).
constexpr std::uint64_t kColourStream = 0x50F7EC0104ULL;

// A grey layer's row of the blur's input: sharp - background, with background 1 (the
// values render_into's general path gives: counts ? 0 : 1, minus 1).
void grey_sharp_row(const std::uint16_t* counts, int w, float* row) {
  for (int x = 0; x < w; ++x) row[x] = (counts[x] ? 0.0f : 1.0f) - 1.0f;
}

// A grey layer's blurred row into the mask: v = clamp(row + 1, 0, 1) (FFT round-off only),
// written by the first layer and multiplied in by the others.
// (std::clamp's choices, v < 0 ? 0 : 1 < v ? 1 : v, written as two selects of values, which
// the compiler makes branch-free: the same float, NaN included.)
inline float clamp01(float v) {
  v = v < 0.0f ? 0.0f : v;
  return 1.0f < v ? 1.0f : v;
}
void grey_multiply_row(const float* row, int w, bool first, float* mask) {
  if (first) {
    for (int x = 0; x < w; ++x) mask[x] = clamp01(row[x] + 1.0f);
  } else {
    for (int x = 0; x < w; ++x) {
      const float v = clamp01(row[x] + 1.0f);
      mask[x] *= v;
    }
  }
}

}  // namespace

void assign_layers_and_colours(std::vector<ShapeInstance>& instances, const SoftenParams& params, std::uint64_t seed) {
  params.validate();
  std::vector<double> shares, distances;
  for (const SoftenLayer& l : params.layers) {
    shares.push_back(l.share);
    distances.push_back(l.distance);
  }
  if (params.assign == "random") {
    LayerShares(shares).assign(instances, seed);
  } else {  // "size": the largest instances into the nearest layers
    assign_layers_by_size(instances, shares, distances);
  }
  if (params.colour()) {
    Rng rng(seed, kColourStream);
    for (ShapeInstance& s : instances) {
      const auto c = int(rng.uniform_int(params.palette.size()));
      if (s.colour < 0 || s.colour >= int(params.palette.size())) s.colour = c;
    }
  }
}

std::vector<Image> layer_kernels(const SoftenParams& params_in, int width, int height, std::vector<double>* diameters) {
  SoftenParams params_ = params_in;
  params_.validate();
  Image filter;
  if (!params_.filter.empty()) filter = read_image(params_.filter);
  std::vector<Image> kernels;
  for (std::size_t l = 0; l < params_.layers.size(); ++l) {
    const double d = kernel_diameter_px(params_.layers[l].distance, params_.sun_diameter, params_.plane_width, width);
    const std::string name = "soften.layer[" + std::to_string(l) + "]";
    if (d > std::max(width, height)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.1f", d);
      throw Error(name + ".distance = " + std::to_string(params_.layers[l].distance) + ": its blur kernel (" + buf +
                  " px) is larger than the mask (" + std::to_string(width) + "x" + std::to_string(height) + ")");
    }
    if (diameters) diameters->push_back(d);
    Image k;
    if (d <= 1e-6) {
      k = Image(1, 1, 1, 1.0f);  // at the receiver: sharp
    } else if (filter.empty()) {
      k = disk_kernel(d);
    } else {
      try {
        k = filter_kernel(filter, d);
      } catch (const Error& e) {
        throw Error("filter '" + params_.filter + "': " + e.what());
      }
    }
    if (params_.tile && (k.width > width || k.height > height)) {
      throw Error(name + ": its blur kernel is larger than the tiled mask");
    }
    kernels.push_back(std::move(k));
  }
  return kernels;
}

SoftModel soft_model(const SoftenParams& params, int width, int height) {
  if (params.colour()) {
    throw Error("soften.palette: the soft objective fits a grey guide; a palette (colour mode) cannot be optimised for");
  }
  SoftModel model;
  model.kernels = layer_kernels(params, width, height);
  for (const SoftenLayer& l : params.layers) model.shares.push_back(l.share);
  model.edges = params.tile ? SoftModel::Edges::Wrap
                : params.edge == "open" ? SoftModel::Edges::Open
                                        : SoftModel::Edges::Mirror;
  return model;
}

Softener::Softener(const SoftenParams& params, int width, int height, ExecutionContext& context, const Job& job)
    : width_(width), height_(height), pool_(context.pool()) {
  set_params(params, job);
}

void Softener::set_params(const SoftenParams& params, const Job& job) {
  SoftenParams p = params;
  p.validate();
  const EdgeMode edges = p.tile ? EdgeMode::Wrap : p.edge == "open" ? EdgeMode::Zero : EdgeMode::Mirror;
  std::vector<double> diameters;
  std::vector<Image> kernels = layer_kernels(p, width_, height_, &diameters);
  std::vector<std::unique_ptr<Convolver>> convolvers;
  try {
    for (std::size_t l = 0; l < kernels.size(); ++l) {
      job.throw_if_cancelled("soften");
      if (l < convolvers_.size() && convolvers_[l]->edges() == edges) {
        convolvers_[l]->set_kernel(kernels[l], job);
        convolvers.push_back(std::move(convolvers_[l]));
      } else {
        convolvers.push_back(std::make_unique<Convolver>(width_, height_, kernels[l], edges, pool_, job));
      }
    }
  } catch (...) {  // out of memory, or FFTW could not plan: unusable until a set_params succeeds
    convolvers_.clear();
    throw;
  }
  params_ = std::move(p);
  diameters_ = std::move(diameters);
  kernels_ = std::move(kernels);
  convolvers_ = std::move(convolvers);
}

Softener::~Softener() = default;

SoftMask Softener::render(const std::vector<ElementalShape>& shapes, const std::vector<ShapeInstance>& instances,
                          double shape_size, bool keep_layers, const Job& job) {
  SoftMask out;
  render_into(out, shapes, instances, shape_size, keep_layers, job);
  return out;
}

void Softener::render_into(SoftMask& out, const std::vector<ElementalShape>& shapes,
                           const std::vector<ShapeInstance>& instances, double shape_size, bool keep_layers,
                           const Job& job) {
  job.throw_if_cancelled("soften");
  if (convolvers_.size() != params_.layers.size()) throw Error("soften: the last set_params failed");
  const PlaneFrame frame{width_, height_, shape_size, params_.tile};  // tile: instances wrap across the edges
  const int channels = params_.colour() ? 3 : 1;
  const std::size_t n = std::size_t(width_) * height_;
  const std::size_t layers = params_.layers.size();
  // Every value is written by the first layer (1 * v = v: the same bytes as a mask of ones
  // multiplied), then multiplied by the others': a mask of this size is reused as it is.
  out.sharp.clear();
  out.soft.clear();
  if (layers == 0) {
    out.mask = Image(width_, height_, channels, 1.0f);
  } else if (out.mask.width != width_ || out.mask.height != height_ || out.mask.channels != channels ||
             out.mask.pixels.size() != n * std::size_t(channels)) {
    out.mask = Image(width_, height_, channels);
  }
  out.mask.channel_names.clear();
  const Rgb bg = params_.colour() ? params_.background : Rgb{1.0f, 1.0f, 1.0f};
  // 1. Each layer's instances and its sharp coverage, the layers rendered in parallel
  //    (each by one thread: the same bytes for any pool). A layer's counts are left at zero
  //    by its blur (below), so they are cleared here only after a render that stopped.
  layer_instances_.assign(layers, {});
  for (const ShapeInstance& s : instances) {
    if (s.layer >= 0 && s.layer < int(layers)) layer_instances_[std::size_t(s.layer)].push_back(s);
  }
  layer_counts_.resize(layers);
  layer_counts_zero_.resize(layers, 0);
  layer_ids_.resize(layers);
  layer_scratch_.resize(layers);
  pool_.parallel_for(layers, [&](std::size_t l, int) {
    if (channels == 1) {
      if (!layer_counts_zero_[l] || layer_counts_[l].size() != n) layer_counts_[l].assign(n, 0);
      layer_counts_zero_[l] = 0;
      for (const ShapeInstance& s : layer_instances_[l]) {
        if (job.cancelled()) break;
        rasterize_instance(shapes.at(s.shape), s, frame, +1, layer_counts_[l].data(), nullptr, layer_scratch_[l]);
      }
    } else {
      layer_ids_[l] = render_ids(shapes, layer_instances_[l], frame);
    }
  });
  job.check_in("soften");
  // 2. Blur each layer (background + kernel * (sharp - background)) and multiply. Beyond
  //    the frame the convolver sees the layer mirrored (edge "mirror"), the background
  //    (sharp - background = 0: "open") or the opposite edge (tile). The sharp layer is
  //    made a row at a time as the convolver reads it, and the blurred one multiplied into
  //    the mask as it comes out (no planes between).
  const double units = double(layers * std::size_t(channels)) + 1.0;  // + the sharp layers
  job.report(1.0 / units, "sharp layers");
  const int w = width_;
  for (std::size_t l = 0; l < layers; ++l) {
    const auto& mine = layer_instances_[l];
    Image sharp, soft;
    if (keep_layers) {
      sharp = Image(width_, height_, channels);
      soft = Image(width_, height_, channels);
    }
    std::uint16_t* counts = channels == 1 ? layer_counts_[l].data() : nullptr;
    for (int c = 0; c < channels; ++c) {
      job.check_in("soften");
      const float b = bg[c];
      const auto sharp_value = [&](std::size_t i) {
        if (channels == 1) return counts[i] ? 0.0f : 1.0f;
        const std::int32_t id = layer_ids_[l][i];
        return id < 0 ? b : params_.palette[std::size_t(std::max(0, mine[std::size_t(id)].colour))][c];
      };
      float* mask = out.mask.pixels.data();
      const bool first = l == 0;
      if (counts && !keep_layers) {
        // Grey, layers not kept (an animation's frames): the same values as below, in
        // loops without the per-pixel choices, so the compiler vectorises them.
        convolvers_[l]->convolve_rows(
            [&](int y, float* row) { grey_sharp_row(counts + std::size_t(y) * std::size_t(w), w, row); },
            [&](int y, const float* row) {
              std::uint16_t* c_row = counts + std::size_t(y) * std::size_t(w);
              grey_multiply_row(row, w, first, mask + std::size_t(y) * std::size_t(w));
              std::fill(c_row, c_row + std::size_t(w), std::uint16_t(0));
            },
            job);
        layer_counts_zero_[l] = 1;
        const std::string message = "layer " + std::to_string(l + 1) + "/" + std::to_string(layers);
        job.report(double(l * std::size_t(channels) + std::size_t(c) + 2) / units, message);
        continue;
      }
      convolvers_[l]->convolve_rows(
          [&](int y, float* row) {
            const std::size_t i0 = std::size_t(y) * std::size_t(w);
            for (int x = 0; x < w; ++x) row[x] = sharp_value(i0 + std::size_t(x)) - b;
          },
          [&](int y, const float* row) {
            const std::size_t i0 = std::size_t(y) * std::size_t(w);
            for (int x = 0; x < w; ++x) {
              const std::size_t i = i0 + std::size_t(x);
              const float v = std::clamp(row[x] + b, 0.0f, 1.0f);  // FFT round-off only
              if (keep_layers) {
                sharp.pixels[i * channels + c] = sharp_value(i);
                soft.pixels[i * channels + c] = v;
              }
              float& m = mask[i * channels + c];
              m = first ? v : m * v;
            }
            if (counts) std::fill(counts + i0, counts + i0 + std::size_t(w), std::uint16_t(0));
          },
          job);
      if (counts) layer_counts_zero_[l] = 1;
      const std::string message = "layer " + std::to_string(l + 1) + "/" + std::to_string(layers);
      job.report(double(l * std::size_t(channels) + std::size_t(c) + 2) / units, message);
    }
    if (keep_layers) {
      out.sharp.push_back(std::move(sharp));
      out.soft.push_back(std::move(soft));
    }
  }
}

}  // namespace chiaro
