#include "chiaro/pattern/assembly.h"

#include <algorithm>
#include <cmath>
#include <future>
#include <string_view>

#include "chiaro/core/context.h"
#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/core/hash.h"
#include "chiaro/pattern/params.h"

namespace chiaro {

static_assert(PatternParams::kMaxSize == kMaxGuideSize, "the guide's size cap is the pattern's");

namespace {

int height_for(int width, int height, int image_width, int image_height) {
  if (height > 0) return height;
  const int h = std::max(1, int(std::lround(double(width) * image_height / image_width)));
  return std::min(h, PatternParams::kMaxSize);
}

/// From this many pixels (2048²: 16 MB of floats) resolve_guide makes the resized guide's
/// buffer while it reads the file.
constexpr std::size_t kOverlapPixels = std::size_t(2048) * 2048;

void check_width(int width) {
  if (width < 1 || width > PatternParams::kMaxSize) {
    throw Error("guide: the rendering width " + std::to_string(width) + " is out of range [1, " +
                std::to_string(PatternParams::kMaxSize) + "]");
  }
}

}  // namespace

ResolvedGuide resolve_guide(const std::string& source, int width, int height, ExecutionContext* context) {
  check_width(width);
  ResolvedGuide g;
  g.info.source = source;
  if (source == kBuiltinGuide) {
    if (height == 0) height = width;
    g.info.width = g.info.height = kBuiltinGuideSize;
    g.image = builtin_guide(width, height);
    return g;
  }
  // With the size known (--size WxH) and a second thread, the resized guide's buffer is
  // made (its pages first touched: 268 MB at 8192²) on another thread while this one reads
  // the file (and loads the image module, ~0.3 s): only the time changes. (A file already at
  // that size leaves the buffer unused.)
  std::future<Image> buffer;
  if (height > 0 && context != nullptr && context->threads() > 1 &&
      std::size_t(width) * std::size_t(height) >= kOverlapPixels) {
    buffer = std::async(std::launch::async, [width, height] { return Image(width, height, 1); });
  }
  Image original = value_channel(read_image(source));
  g.info.width = original.width;
  g.info.height = original.height;
  g.info.hash = file_hash(source);
  height = height_for(width, height, original.width, original.height);
  // The file is read once.
  g.image = fit_guide(std::move(original), width, height, context, buffer.valid() ? buffer.get() : Image());
  return g;
}

ResolvedGuide resolve_guide(const Image& image, int width, int height, const std::string& source,
                            ExecutionContext* context) {
  check_width(width);
  if (image.empty()) throw Error("guide: the image is empty");
  ResolvedGuide g;
  g.info.source = source.empty() ? "memory" : source;
  g.info.width = image.width;
  g.info.height = image.height;
  Image value = value_channel(image);
  g.info.hash = content_hash(std::string_view(reinterpret_cast<const char*>(value.pixels.data()),
                                              value.pixels.size() * sizeof(float)));
  g.image = fit_guide(std::move(value), width, height_for(width, height, image.width, image.height), context);
  return g;
}

std::vector<ElementalShape> load_shapes(const std::vector<std::string>& sources, const PatternParams& params) {
  if (sources.empty()) throw Error("pattern: no elemental shape given");
  std::vector<ElementalShape> shapes;
  shapes.reserve(sources.size());
  for (const std::string& s : sources) shapes.push_back(shape_from_source(s, params.orient == "auto"));
  return shapes;
}

namespace {

PatternAssembly finish(ResolvedGuide guide, const std::vector<std::string>& shape_sources, PatternParams params) {
  PatternAssembly a;
  params.width = guide.image.width;
  params.height = guide.image.height;
  a.shapes = load_shapes(shape_sources, params);
  a.guide = std::move(guide);
  a.params = std::move(params);
  return a;
}

}  // namespace

PatternAssembly assemble_pattern(const std::string& guide_source, const std::vector<std::string>& shape_sources,
                                 PatternParams params, ExecutionContext* context) {
  params.validate();
  ResolvedGuide guide = resolve_guide(guide_source, params.width, params.height, context);
  return finish(std::move(guide), shape_sources, std::move(params));
}

PatternAssembly assemble_pattern(const Image& guide, const std::vector<std::string>& shape_sources, PatternParams params,
                                 const std::string& guide_source, ExecutionContext* context) {
  params.validate();
  ResolvedGuide g = resolve_guide(guide, params.width, params.height, guide_source, context);
  return finish(std::move(g), shape_sources, std::move(params));
}

namespace {

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

/// params at the pattern's optimisation size, or an error naming both sizes.
PatternParams continuation_params(const Pattern& pattern, PatternParams params, const std::string& source) {
  const int w = pattern.params.width, h = pattern.params.height;
  if (params.width != w || (params.height != 0 && params.height != h)) {
    throw Error(source + ": the size " + size_text(params.width, params.height) +
                " is not the pattern's optimisation size " + size_text(w, h) +
                " (a pattern continues at the size it was optimised at)");
  }
  params.height = h;
  params.validate();
  return params;
}

}  // namespace

PatternAssembly assemble_continuation(const Pattern& pattern, PatternParams params, const std::string& guide_source,
                                      const std::string& source, ExecutionContext* context) {
  params = continuation_params(pattern, std::move(params), source);
  const std::string& g = guide_source.empty() ? pattern.guide.source : guide_source;
  if (g == "memory" || g.empty()) {
    throw Error(source + ": its guide was given in memory (guide.source \"" + pattern.guide.source +
                "\"): name the guide to continue with");
  }
  PatternAssembly a;
  a.guide = resolve_guide(g, params.width, params.height, context);
  a.shapes = pattern.shapes;
  a.params = std::move(params);
  return a;
}

PatternAssembly assemble_continuation(const Pattern& pattern, const Image& guide, PatternParams params,
                                      const std::string& guide_source, const std::string& source,
                                      ExecutionContext* context) {
  params = continuation_params(pattern, std::move(params), source);
  PatternAssembly a;
  a.guide = resolve_guide(guide, params.width, params.height,
                          guide_source.empty() ? pattern.guide.source : guide_source, context);
  a.shapes = pattern.shapes;
  a.params = std::move(params);
  return a;
}

void continue_pattern(PatternOptimizer& optimizer, const Pattern& pattern, const std::string& source) {
  if (optimizer.width() != pattern.params.width || optimizer.height() != pattern.params.height) {
    throw Error(source + ": the optimiser's size " + size_text(optimizer.width(), optimizer.height()) +
                " is not the pattern's optimisation size " + size_text(pattern.params.width, pattern.params.height));
  }
  try {
    optimizer.set_instances(pattern.instances);
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }
  optimizer.set_iterations(pattern.iterations);
}

Pattern make_pattern(const PatternOptimizer& optimizer, const GuideInfo& guide, StopReason reason,
                     const GuideInfo& weight) {
  Pattern p;
  p.shapes = optimizer.shapes();
  p.instances = optimizer.instances();
  p.params = optimizer.params();
  p.guide = guide;
  p.z = optimizer.z();
  p.iterations = optimizer.iterations();
  p.stop_reason = to_string(reason);
  p.elapsed_s = optimizer.elapsed_s();
  if (optimizer.has_weight() && !weight.source.empty()) p.weight = weight;
  return p;
}

namespace {

ResolvedWeight checked_weight(Image weight, int width, int height, const std::string& what) {
  if (weight.channels != 1) {
    throw Error(what + " has " + std::to_string(weight.channels) +
                " channels: a weight map is a 1-channel data image (an EXR with one channel Y, a grey PNG)");
  }
  if (weight.width != width || weight.height != height) {
    throw Error(what + " is " + std::to_string(weight.width) + "x" + std::to_string(weight.height) +
                ", not the optimisation size " + std::to_string(width) + "x" + std::to_string(height));
  }
  try {
    (void)quantise_weight(weight, "the weight map");  // negative, NaN, infinite, all 0: refused here, named
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
  ResolvedWeight r;
  r.info.width = weight.width;
  r.info.height = weight.height;
  r.image = std::move(weight);
  return r;
}

}  // namespace

ResolvedWeight resolve_weight(const std::string& path, int width, int height, const std::string& what) {
  ResolvedWeight r = checked_weight(read_image(path), width, height, what);
  r.info.source = path;
  r.info.hash = file_hash(path);
  return r;
}

ResolvedWeight resolve_weight(Image image, int width, int height, const std::string& source, const std::string& what) {
  ResolvedWeight r = checked_weight(std::move(image), width, height, what);
  r.info.source = source.empty() ? "array" : source;
  r.info.hash = content_hash(std::string_view(reinterpret_cast<const char*>(r.image.pixels.data()),
                                              r.image.pixels.size() * sizeof(float)));
  return r;
}

}  // namespace chiaro
