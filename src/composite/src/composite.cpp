#include "chiaro/composite/composite.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "chiaro/composite/exif.h"
#include "chiaro/composite/linear_image.h"
#include "chiaro/core/error.h"

namespace chiaro {

namespace {

std::string size_text(const ImageFileInfo& i) { return std::to_string(i.width) + "x" + std::to_string(i.height); }

std::string g_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

void CompositeParams::validate() const {
  if (exposures.size() < 2) {
    throw Error("at least two exposures are needed (got " + std::to_string(exposures.size()) + ")");
  }
  if (exposures.size() > 255) throw Error("at most 255 exposures (got " + std::to_string(exposures.size()) + ")");
  if (mask.empty() == weights.empty()) {
    throw Error(mask.empty() ? "give a mask (index mask) or weights (one grey mask per exposure)"
                             : "give either mask or weights, not both");
  }
  if (!weights.empty() && weights.size() != exposures.size()) {
    throw Error("weights: " + std::to_string(weights.size()) + " weight mask(s) for " +
                std::to_string(exposures.size()) + " exposures (give one per exposure, in the same order)");
  }
  if (!mask.empty() && !mask_colours.empty() && mask_colours.size() != exposures.size()) {
    throw Error("mask_colors: " + std::to_string(mask_colours.size()) + " colour(s) for " +
                std::to_string(exposures.size()) + " exposures (give one per exposure, in the same order)");
  }
  if (!mask.empty() && mask_colours.empty()) default_mask_colours(int(exposures.size()));  // throws if > 8
  if (!(mask_tolerance >= 0.0 && mask_tolerance <= 2.0)) {
    throw Error("mask_tolerance " + g_text(mask_tolerance) + " is out of range [0, 2]");
  }
  if (!(feather >= 0.0 && feather <= 1000.0)) throw Error("feather " + g_text(feather) + " is out of range [0, 1000]");
  if (levels < 0 || levels > 30) throw Error("levels " + std::to_string(levels) + " is out of range [0, 30]");
  if (!(transition >= 0.0 && transition <= 10000.0)) {
    throw Error("transition " + g_text(transition) + " is out of range [0, 10000]");
  }
  if (!mask.empty() && transition > 0.0 && std::ceil(3.0 * feather) > transition) {
    throw Error("feather " + g_text(feather) + " blurs the weights over " + g_text(std::ceil(3.0 * feather)) +
                " px, farther than transition " + g_text(transition) +
                " px: give a larger transition (or 0 for no bound)");
  }
}

namespace {

/// The weights, the bounded transition and the blend, shared by the file and the in-memory
/// paths: `mask` (an index mask, when params.mask names one) or `masks` (the weight masks),
/// exposure i from `exposure(i)` (linear, width x height x channels, already scaled).
Image blend_under_masks(const CompositeParams& params, int width, int height, int channels, const Image* mask,
                        const std::vector<Image>& masks, const std::function<Image(std::size_t)>& exposure,
                        ExecutionContext& context, const Job& job) {
  ThreadPool& pool = context.pool();
  const std::size_t n = params.exposures.size();
  std::vector<Image> weights;
  if (!params.mask.empty()) {
    const std::vector<Rgb> colours =
        params.mask_colours.empty() ? default_mask_colours(int(n)) : params.mask_colours;
    weights = index_mask_weights(*mask, params.mask, colours, params.mask_tolerance, width, height);
  } else {
    weights = grey_mask_weights(masks, "weights", width, height);
  }
  // The bounded transition of an index mask: which pixels stay unblended (decided on the
  // weights before the feather), and the levels that reach no farther than the band.
  BlendMode mode = params.blend;
  int levels = params.levels;
  std::vector<int> unblended;
  Image fixed;
  if (!params.mask.empty() && params.transition > 0.0) {
    unblended = unblended_exposures(weights, params.transition);
    const int cap = levels_within(params.transition - std::ceil(3.0 * params.feather));
    levels = std::min(levels > 0 ? levels : auto_pyramid_levels(width, height), cap);
    if (levels == 0) mode = BlendMode::Alpha;  // a pyramid of no reductions is the weighted sum
    fixed = Image(width, height, channels);
  }
  for (Image& w : weights) gaussian_blur(w, params.feather, pool);

  auto blender = make_blender(mode, width, height, channels, pool, levels);
  for (std::size_t i = 0; i < n; ++i) {
    job.throw_if_cancelled("composite");
    const Image e = exposure(i);
    blender->add(e, weights[i]);
    if (!unblended.empty()) {
      const std::size_t c = std::size_t(channels);
      for (std::size_t p = 0; p < unblended.size(); ++p) {
        if (unblended[p] == int(i)) std::copy_n(&e.pixels[p * c], c, &fixed.pixels[p * c]);
      }
    }
    job.report(double(i + 1) / double(n + 1), "exposure " + std::to_string(i + 1) + "/" + std::to_string(n));
  }
  job.throw_if_cancelled("composite");
  Image out = blender->finish();
  const std::size_t count = out.pixels.size(), chunks = std::size_t(4 * pool.size());
  const std::size_t c = std::size_t(channels);
  pool.parallel_for(chunks, [&](std::size_t k, int) {
    for (std::size_t i = count * k / chunks; i < count * (k + 1) / chunks; ++i) {
      const float v = !unblended.empty() && unblended[i / c] >= 0 ? fixed.pixels[i] : out.pixels[i];
      out.pixels[i] = std::max(0.0f, v);
    }
  });
  job.report(1.0, "blended");
  return out;
}

}  // namespace

Image composite_files(const CompositeParams& params, ExecutionContext& context, const Job& job) {
  ThreadPool& pool = context.pool();
  params.validate();
  const std::size_t n = params.exposures.size();
  // Headers first: missing, corrupt or mismatched files are reported before any work.
  std::vector<ImageFileInfo> info;
  for (const std::string& path : params.exposures) info.push_back(read_image_info(path));
  const bool same_size = std::all_of(info.begin(), info.end(), [&](const ImageFileInfo& i) {
    return i.width == info[0].width && i.height == info[0].height;
  });
  if (!same_size) {
    std::string list;
    for (std::size_t i = 0; i < n; ++i) list += (i ? ", " : "") + params.exposures[i] + " " + size_text(info[i]);
    throw Error("the exposures differ in size: " + list);
  }
  const bool same_channels = std::all_of(info.begin(), info.end(), [&](const ImageFileInfo& i) {
    return i.channels == info[0].channels;
  });
  if (!same_channels) {
    std::string list;
    for (std::size_t i = 0; i < n; ++i) {
      list += (i ? ", " : "") + params.exposures[i] + " " + std::to_string(info[i].channels);
    }
    throw Error("the exposures differ in their number of channels: " + list);
  }
  std::vector<double> scale(n, 1.0);
  if (params.normalize_exposure) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!info[i].exposure_time) {
        throw Error("normalize_exposure: '" + params.exposures[i] + "' has no EXIF ExposureTime");
      }
      scale[i] = *info[0].exposure_time / *info[i].exposure_time;
    }
  }
  const int width = info[0].width, height = info[0].height, channels = info[0].channels;
  Image mask;
  std::vector<Image> masks;
  if (!params.mask.empty()) {
    mask = read_image(params.mask);
  } else {
    for (const std::string& path : params.weights) masks.push_back(read_image(path));
  }
  const auto exposure = [&](std::size_t i) {
    Image e = read_linear_image(params.exposures[i], pool);
    if (e.width != width || e.height != height || e.channels != channels) {
      throw Error("cannot read image '" + params.exposures[i] + "': its pixels do not match its header");
    }
    if (scale[i] != 1.0) {
      const float s = float(scale[i]);
      const int cc = colour_channels(channels);
      for (std::size_t p = 0; p < e.pixels.size(); ++p) {
        if (int(p % std::size_t(channels)) < cc) e.pixels[p] *= s;
      }
    }
    return e;
  };
  return blend_under_masks(params, width, height, channels, &mask, masks, exposure, context, job);
}

Image composite_images(const CompositeParams& params, const std::vector<Image>& exposures, const Image* mask,
                       const std::vector<Image>& weights, ExecutionContext& context, const Job& job) {
  params.validate();
  if (params.normalize_exposure) throw Error("normalize_exposure needs exposure files (their EXIF ExposureTime)");
  const std::size_t n = params.exposures.size();
  if (exposures.size() != n || (!params.mask.empty() && !mask) || (params.mask.empty() && weights.size() != n)) {
    throw InternalError("composite_images: the images do not match params' names");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (exposures[i].width < 1 || exposures[i].height < 1 || exposures[i].channels < 1) {
      throw Error("exposure '" + params.exposures[i] + "' is empty");
    }
  }
  const Image& first = exposures.front();
  const bool same_size = std::all_of(exposures.begin(), exposures.end(), [&](const Image& e) {
    return e.width == first.width && e.height == first.height;
  });
  if (!same_size) {
    std::string list;
    for (std::size_t i = 0; i < n; ++i) {
      list += (i ? ", " : "") + params.exposures[i] + " " + std::to_string(exposures[i].width) + "x" +
              std::to_string(exposures[i].height);
    }
    throw Error("the exposures differ in size: " + list);
  }
  const bool same_channels =
      std::all_of(exposures.begin(), exposures.end(), [&](const Image& e) { return e.channels == first.channels; });
  if (!same_channels) {
    std::string list;
    for (std::size_t i = 0; i < n; ++i) {
      list += (i ? ", " : "") + params.exposures[i] + " " + std::to_string(exposures[i].channels);
    }
    throw Error("the exposures differ in their number of channels: " + list);
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (const float v : exposures[i].pixels) {
      if (!std::isfinite(v)) throw Error("exposure '" + params.exposures[i] + "' has a value that is not finite");
    }
  }
  return blend_under_masks(params, first.width, first.height, first.channels, mask, weights,
                           [&](std::size_t i) { return exposures[i]; }, context, job);
}

}  // namespace chiaro
