#include "chiaro/render/shot.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <vector>

#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/pattern/params.h"
#include "chiaro/pattern/pattern_file.h"

namespace chiaro::render {

namespace {

void refuse_gobo(const GoboControls& g) {
  const std::string why = " changes what the light fraction means; the shot pull-back needs ";
  if (g.density != 1.0f) throw Error("sun.density = " + std::to_string(g.density) + why + "density = 1");
  if (g.invert) throw Error("sun.invert = true" + why + "invert = false");
  if (g.tint.x != 1.0f || g.tint.y != 1.0f || g.tint.z != 1.0f) throw Error("sun.tint" + why + "tint = [1, 1, 1]");
}

// The value at rank r (0-based) of v (reordered).
float rank_value(std::vector<float>& v, std::size_t r) {
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(r), v.end());
  return v[r];
}

// The plane framed on the samples (docs/shot.md "Framing"): the sun's orientation, the
// extent of the samples' plane coordinates trimmed by 1% each side, grown to `aspect`.
MaskFrame frame_on_samples(const Sun& sun, const std::vector<Renderer::SunSample>& samples, double aspect) {
  MaskFrame f = mask_frame(sun, aspect);
  std::vector<float> a(samples.size()), b(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Vec3 d = samples[i].position - f.centre;
    a[i] = dot(d, f.right);
    b[i] = dot(d, f.up);
  }
  const std::size_t n = samples.size();
  const std::size_t lo = std::size_t(std::floor(0.01 * double(n)));
  const std::size_t hi = std::min(n - 1, std::size_t(std::ceil(0.99 * double(n))) - 1);
  const float a0 = rank_value(a, lo), a1 = rank_value(a, std::max(lo, hi));
  const float b0 = rank_value(b, lo), b1 = rank_value(b, std::max(lo, hi));
  // A point or a line of samples still gets a plane (1e-4 of the other side, or of 1 unit).
  float w = std::max(a1 - a0, 0.0f), h = std::max(b1 - b0, 0.0f);
  const float floor_size = 1e-4f * std::max({w, h, 1.0f});
  w = std::max(w, floor_size);
  h = std::max(h, floor_size);
  if (double(h) / double(w) < aspect) {
    h = float(double(w) * aspect);
  } else {
    w = float(double(h) / aspect);
  }
  f.centre = f.centre + f.right * (0.5f * (a0 + a1)) + f.up * (0.5f * (b0 + b1));
  f.width = w;
  f.height = h;
  return f;
}

struct Unseen {
  std::size_t count = 0;
  float value = 0, weight = 0;
};

// The unseen texels of `shot` in `guide` and `weight` (the shot's size): *value (null: the
// n-weighted mean of Ḡ) at weight_factor x the mean n of the seen texels. The one fill of
// shot_guide and shot_fit_maps.
Unseen fill_unseen(const ShotGuide& shot, const float* value, float weight_factor, Image& guide, Image& weight) {
  std::size_t seen = 0;
  for (std::uint8_t s : shot.seen) seen += s;
  if (seen == 0 || !(shot.seen_weight_sum > 0)) throw Error("shot: no mask texel is seen by the camera: nothing to fit");
  Unseen u;
  u.count = shot.seen.size() - seen;
  u.value = value ? *value : float(std::clamp(shot.seen_value_sum / shot.seen_weight_sum, 0.0, 1.0));
  u.weight = float(double(weight_factor) * shot.seen_weight_sum / double(seen));
  for (std::size_t k = 0; k < shot.seen.size(); ++k) {
    if (shot.seen[k]) continue;
    guide.pixels[k] = u.value;
    weight.pixels[k] = u.weight;
  }
  return u;
}

}  // namespace

ShotGuide shot_guide(Renderer& renderer, const Camera& camera, const Image& painting, const ShotOptions& options,
                     const Job& job) {
  const Scene& scene = renderer.scene();
  const int MW = options.mask_width, MH = options.mask_height;
  if (MW < 1 || MH < 1 || MW > LightViewFile::kMaxPixels || MH > LightViewFile::kMaxPixels) {
    throw Error("shot: the mask size " + std::to_string(MW) + "x" + std::to_string(MH) + " must be in [1, " +
                std::to_string(LightViewFile::kMaxPixels) + "] each way");
  }
  if (!(options.unseen_weight >= 0.0f && std::isfinite(options.unseen_weight))) {
    throw Error("shot: unseen_weight " + std::to_string(options.unseen_weight) + " must be >= 0");
  }
  if (options.unseen_value && !(*options.unseen_value >= 0.0f && *options.unseen_value <= 1.0f)) {
    throw Error("shot: unseen_value " + std::to_string(*options.unseen_value) + " must be in [0, 1]");
  }
  refuse_gobo(scene.sun.gobo);
  RenderOptions ro;
  ro.width = options.width > 0 ? options.width : scene.render.width;
  ro.height = options.height > 0 ? options.height : scene.render.height;
  ro.spp = options.spp > 0 ? options.spp : scene.render.spp;
  ro.seed = options.seed ? *options.seed : scene.render.seed;
  const int W = ro.width, H = ro.height;
  if (painting.empty() || painting.channels != 1) {
    throw Error("shot: the painting must be a non-empty one-channel (value) image");
  }
  const int pw = painting.width, ph = painting.height;
  // The camera's aspect within a pixel of the painting's either way.
  const bool same_aspect = std::abs(double(ph) - double(pw) * H / W) <= 1.0 || std::abs(double(pw) - double(ph) * W / H) <= 1.0;
  if (!same_aspect) {
    std::ostringstream os;
    os << "shot: the painting is " << pw << "x" << ph << " but the camera's image is " << W << "x" << H
       << " (width/height " << double(W) / H << "): paint at the camera's aspect, e.g. " << pw << "x"
       << std::max(1L, std::lround(double(pw) * H / W));
    throw Error(os.str());
  }
  const Image V = fit_guide(painting, W, H);

  const View view = camera_view(camera, W, H);
  const std::vector<Renderer::SunSample> samples = renderer.sun_samples(view, ro, nullptr, job);
  if (samples.empty()) {
    throw Error("shot: camera '" + camera.name +
                "' sees no surface lit by the sun (a Lambert object facing it, unshadowed): nothing to pull back");
  }

  ShotGuide out;
  out.scene_plane = scene.sun.plane_given;
  const double aspect = out.scene_plane ? plane_aspect(scene.sun, MW, MH, "the shot's mask size") : double(MH) / MW;
  out.frame = out.scene_plane ? mask_frame(scene.sun, aspect) : frame_on_samples(scene.sun, samples, aspect);
  const MaskLookup lookup(out.frame, scene.sun.gobo, MW, MH);

  // The sums in sample order: the same bytes for any thread count (the tracing above is
  // the parallel part; a look-up is a few multiplications).
  const std::size_t texels = std::size_t(MW) * std::size_t(MH);
  std::vector<double> n(texels, 0.0), sum(texels, 0.0);
  const double per_sample = 1.0 / double(ro.spp);
  for (const Renderer::SunSample& sample : samples) {
    const MaskFootprint f = lookup.footprint(sample.position);
    const double v = double(V.pixels[sample.pixel]) * per_sample;
    for (int j = 0; j < f.count; ++j) {
      const std::size_t k = std::size_t(f.index[j]);
      n[k] += double(f.weight[j]) * per_sample;
      sum[k] += double(f.weight[j]) * v;
    }
    if (f.count > 0) ++out.samples;
  }
  out.guide = Image(MW, MH, 1, 0.0f);
  out.weight = Image(MW, MH, 1, 0.0f);
  out.guide.channel_names = {"Y"};
  out.weight.channel_names = {"Y"};
  out.seen.assign(texels, 0);
  for (std::size_t k = 0; k < texels; ++k) {
    if (n[k] <= 0) continue;
    out.seen[k] = 1;
    out.seen_weight_sum += n[k];
    out.seen_value_sum += sum[k];
    out.weight.pixels[k] = float(n[k]);
    out.guide.pixels[k] = float(std::clamp(sum[k] / n[k], 0.0, 1.0));
  }
  if (out.seen_weight_sum <= 0) {
    throw Error("shot: camera '" + camera.name + "' sees no sunlit surface inside the mask plane (wrap \"black\")");
  }
  const float* value = options.unseen_value ? &*options.unseen_value : nullptr;
  const Unseen u = fill_unseen(out, value, options.unseen_weight, out.guide, out.weight);
  out.unseen = u.count;
  out.unseen_value = u.value;
  out.unseen_weight = u.weight;
  job.report(1.0, "pulled back " + std::to_string(out.samples) + " samples");
  return out;
}

ShotFitMaps shot_fit_maps(const ShotGuide& shot, const PatternParams& params) {
  params.validate();
  const std::size_t texels = std::size_t(shot.guide.width) * std::size_t(shot.guide.height);
  if (shot.guide.channels != 1 || shot.weight.width != shot.guide.width || shot.weight.height != shot.guide.height ||
      shot.weight.channels != 1 || shot.seen.size() != texels) {
    throw Error("shot_fit_maps: the shot's guide, weight and seen texels differ in size (not a shot_guide result)");
  }
  ShotFitMaps out;
  out.guide = shot.guide;
  out.weight = shot.weight;
  out.guide.channel_names = {"Y"};
  out.weight.channel_names = {"Y"};
  const float given = float(params.unseen_value);
  const Unseen u = fill_unseen(shot, params.unseen_value < 0 ? nullptr : &given, float(params.unseen_weight), out.guide,
                               out.weight);
  out.unseen = u.count;
  out.unseen_value = u.value;
  out.unseen_weight = u.weight;
  return out;
}

LightViewFile shot_view_file(const Scene& scene, const ShotGuide& shot, const std::string& image_name) {
  LightViewFile v;
  v.scene = scene.path;
  v.image = std::filesystem::path(image_name).filename().string();
  v.pixels_width = shot.guide.width;
  v.pixels_height = shot.guide.height;
  v.frame = shot.frame;
  return v;
}

namespace {

std::string vec_text(Vec3 v) {
  std::ostringstream os;
  os << "[" << v.x << ", " << v.y << ", " << v.z << "]";
  return os.str();
}

}  // namespace

PatternPlane pattern_plane(const Pattern& pattern, const Scene& scene, const std::string& source) {
  PatternPlane out;
  if (pattern.view.is_null()) return out;
  const LightViewFile v = light_view_from_json(pattern.view.dump(), source + ": view");
  out.recorded = v.frame;
  const Vec3 sun = normalize(scene.sun.direction);
  if (dot(-v.frame.forward, sun) < 1.0f - 1e-5f) {
    throw Error(source + ": the pattern was fitted for the sun direction " + vec_text(-v.frame.forward) +
                " but the scene's sun.direction is " + vec_text(sun) +
                ": the recorded mask plane would misplace the light (fit the shot again, or render its mask, "
                "chiaro pattern --from, with --mask alone on the scene's plane)");
  }
  if (scene.sun.plane_given) {
    const MaskFrame f = mask_frame(scene.sun, double(v.frame.height) / v.frame.width);
    const float tol = 1e-4f * std::max(v.frame.width, 1e-3f);
    const bool differs = length(f.centre - v.frame.centre) > tol || std::abs(f.width - v.frame.width) > tol ||
                         (scene.sun.plane_height > 0 && std::abs(f.height - v.frame.height) > tol) ||
                         length(f.up - v.frame.up) > 1e-4f;
    if (differs) {
      std::ostringstream os;
      os << source << " records the mask plane it was fitted on (centre " << vec_text(v.frame.centre) << ", "
         << v.frame.width << " x " << v.frame.height << "); the scene's sun.centre " << vec_text(f.centre)
         << ", plane_width " << f.width
         << " differ and are not used (render the mask with chiaro pattern --from and pass it alone as the mask to "
            "light the scene's plane)";
      out.warning = os.str();
    }
  }
  return out;
}

LightMask pattern_light_mask(Image mask, const PatternPlane& plane, const Scene& scene, const std::string& name) {
  if (!plane.recorded) {
    const double aspect = plane_aspect(scene.sun, mask.width, mask.height, name);
    return LightMask(std::move(mask), mask_frame(scene.sun, aspect), scene.sun.gobo, name);
  }
  const MaskFrame& frame = *plane.recorded;
  const double want = double(frame.height) / frame.width, have = double(mask.height) / mask.width;
  if (std::abs(have / want - 1.0) > 0.005) {
    std::ostringstream os;
    os << "light mask '" << name << "' is " << mask.width << "x" << mask.height << " (height/width " << have
       << ") but the pattern's recorded mask plane is " << frame.width << " x " << frame.height << " (height/width "
       << want << "): expected a mask of " << mask.width << "x" << std::lround(mask.width * want) << " pixels";
    throw Error(os.str());
  }
  return LightMask(std::move(mask), frame, scene.sun.gobo, name);
}

}  // namespace chiaro::render
