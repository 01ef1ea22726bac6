#include "chiaro/material/brightness.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>

#include "chiaro/core/error.h"

namespace chiaro {

namespace {

constexpr std::size_t kBlock = 4096;

bool finite3(const Vec3& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

float unit_or_zero(float v, float hi) { return v > 0.0f ? std::min(v, hi) : 0.0f; }  // NaN → 0

void validate(const Lighting& l) {
  for (std::size_t i = 0; i < l.directional.size(); ++i) {
    const DirectionalLight& d = l.directional[i];
    const double len2 = double(d.direction[0]) * d.direction[0] + double(d.direction[1]) * d.direction[1] +
                        double(d.direction[2]) * d.direction[2];
    if (!finite3(d.direction) || !(len2 > 0.0)) {
      throw Error("directional light " + std::to_string(i + 1) + ": the direction must be a non-zero vector");
    }
    if (!(d.intensity >= 0.0f) || !std::isfinite(d.intensity)) {
      throw Error("directional light " + std::to_string(i + 1) + ": the intensity must be >= 0");
    }
  }
  for (std::size_t i = 0; i < l.points.size(); ++i) {
    if (!finite3(l.points[i].position)) throw Error("point light " + std::to_string(i + 1) + ": bad position");
    if (!(l.points[i].intensity >= 0.0f) || !std::isfinite(l.points[i].intensity)) {
      throw Error("point light " + std::to_string(i + 1) + ": the intensity must be >= 0");
    }
  }
  if (!(l.ray_offset >= 0.0f) || !std::isfinite(l.ray_offset)) throw Error("lighting: ray_offset must be >= 0");
}

}  // namespace

std::vector<float> lambert_term(const MeshColors& samples, const Lighting& lighting, ThreadPool& pool,
                                const Job& job) {
  validate(lighting);
  struct Dir {
    Vec3 l;
    double intensity;
    const LightMaskFn* mask;
  };
  std::vector<Dir> dirs;
  for (const DirectionalLight& d : lighting.directional) {
    const double len = std::sqrt(double(d.direction[0]) * d.direction[0] + double(d.direction[1]) * d.direction[1] +
                                 double(d.direction[2]) * d.direction[2]);
    dirs.push_back({{float(-d.direction[0] / len), float(-d.direction[1] / len), float(-d.direction[2] / len)},
                    double(d.intensity),
                    d.mask ? &d.mask : nullptr});
  }
  const std::vector<Vec3>& pos = samples.positions();
  const std::vector<Vec3>& nor = samples.normals();
  const std::size_t n = samples.sample_count();
  std::vector<float> out(n, 0.0f);
  const VisibilityFn* vis = lighting.visibility ? &lighting.visibility : nullptr;
  const float inf = std::numeric_limits<float>::infinity();

  auto one = [&](std::size_t s) {
    const Vec3& p = pos[s];
    const Vec3& nn = nor[s];
    double sum = 0.0;
    auto origin_for = [&](double ndotl) {
      const float o = ndotl < 0.0 ? -lighting.ray_offset : lighting.ray_offset;
      return Vec3{p[0] + nn[0] * o, p[1] + nn[1] * o, p[2] + nn[2] * o};
    };
    for (const Dir& d : dirs) {
      const double ndl = double(nn[0]) * d.l[0] + double(nn[1]) * d.l[1] + double(nn[2]) * d.l[2];
      const double cosine = lighting.two_sided ? std::abs(ndl) : std::max(ndl, 0.0);
      if (!(cosine > 0.0) || d.intensity == 0.0) continue;
      double term = d.intensity * cosine;
      if (d.mask) term *= double(unit_or_zero((*d.mask)(p), inf));
      if (term > 0.0 && vis) term *= double(unit_or_zero((*vis)(origin_for(ndl), d.l, inf), 1.0f));
      sum += term;
    }
    for (const PointLight& q : lighting.points) {
      const double v[3] = {double(q.position[0]) - p[0], double(q.position[1]) - p[1], double(q.position[2]) - p[2]};
      const double d2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
      if (!(d2 > 0.0) || q.intensity == 0.0f) continue;
      const double d = std::sqrt(d2);
      const Vec3 l{float(v[0] / d), float(v[1] / d), float(v[2] / d)};
      const double ndl = (double(nn[0]) * v[0] + double(nn[1]) * v[1] + double(nn[2]) * v[2]) / d;
      const double cosine = lighting.two_sided ? std::abs(ndl) : std::max(ndl, 0.0);
      if (!(cosine > 0.0)) continue;
      double term = double(q.intensity) * cosine;
      if (q.inverse_square) term /= d2;
      if (term > 0.0 && vis) term *= double(unit_or_zero((*vis)(origin_for(ndl), l, float(d)), 1.0f));
      sum += term;
    }
    out[s] = float(std::clamp(sum, 0.0, 1.0));
  };
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  // Bands of blocks: the unit of cancellation and progress.
  const std::size_t band = std::size_t(pool.size()) * 8;
  for (std::size_t b0 = 0; b0 < blocks; b0 += band) {
    job.throw_if_cancelled("brightness");
    const std::size_t count = std::min(band, blocks - b0);
    pool.parallel_for(count, [&](std::size_t i, int) {
      const std::size_t b = b0 + i;
      const std::size_t end = std::min(n, (b + 1) * kBlock);
      for (std::size_t s = b * kBlock; s < end; ++s) one(s);
    });
    const std::size_t done = std::min(n, (b0 + count) * kBlock);
    if (job.progress) job.report(double(done) / double(n), "samples " + std::to_string(done) + "/" + std::to_string(n));
  }
  if (n == 0) job.report(1.0, "no samples");
  return out;
}

std::vector<float> initialise_brightness(const MeshColors& samples, const ShadingCurve& curve,
                                         const Lighting& lighting, ThreadPool& pool, const Job& job) {
  // The Lambert term is the work; f_s is a table lookup per sample (reported at the end).
  Job lambert = job;
  if (job.progress) {
    lambert.progress = [&](double f, std::string_view message) {
      if (f < 1.0) job.report(f, message);
    };
  }
  std::vector<float> s = lambert_term(samples, lighting, pool, lambert);
  const std::size_t n = s.size();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  pool.parallel_for(blocks, [&](std::size_t b, int) {
    const std::size_t end = std::min(n, (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < end; ++i) s[i] = curve.eval(s[i]);
  });
  job.report(1.0, "samples " + std::to_string(n) + "/" + std::to_string(n));
  return s;
}

}  // namespace chiaro
