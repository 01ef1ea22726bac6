#include "chiaro/core/math.h"
#include "chiaro/render/light_mask.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "chiaro/core/error.h"

namespace chiaro::render {

MaskFrame mask_frame(const Sun& sun, double aspect) {
  MaskFrame f;
  f.forward = -normalize(sun.direction);
  if (!camera_basis(f.forward, sun.up, f.right, f.up)) {
    throw Error("sun.up is parallel to sun.direction: the mask plane has no up direction (choose another sun.up)");
  }
  f.centre = sun.centre;
  f.width = sun.plane_width;
  f.height = sun.plane_height > 0 ? sun.plane_height : float(sun.plane_width * aspect);
  return f;
}

double plane_aspect(const Sun& sun, int mask_width, int mask_height, const std::string& mask_name) {
  if (mask_width <= 0 || mask_height <= 0) {
    return sun.plane_height > 0 ? double(sun.plane_height) / sun.plane_width : 1.0;
  }
  const double mask_aspect = double(mask_height) / mask_width;
  if (sun.plane_height > 0) {
    const double plane = double(sun.plane_height) / sun.plane_width;
    if (std::abs(mask_aspect / plane - 1.0) > 0.005) {
      std::ostringstream os;
      os << "light mask '" << mask_name << "' is " << mask_width << "x" << mask_height << " (height/width "
         << mask_aspect << ") but the mask plane sun.plane_width x sun.plane_height is " << sun.plane_width << " x "
         << sun.plane_height << " (height/width " << plane << "): expected a mask of " << mask_width << "x"
         << std::lround(mask_width * plane) << " pixels, or leave sun.plane_height out";
      throw Error(os.str());
    }
    return plane;
  }
  return mask_aspect;
}

namespace {

// The first non-finite value of the kept pixels, in the order pixel by pixel, channel by
// channel: its pixel. A row is first tested as a whole (no branch per value).
bool first_non_finite(const Image& image, int& x_out, int& y_out) {
  const int c = image.channels;
  const std::size_t row = std::size_t(image.width) * std::size_t(c);
  constexpr std::uint32_t kExponent = 0x7f800000u;  // all ones: infinity or NaN
  for (int y = 0; y < image.height; ++y) {
    const float* p = image.pixels.data() + std::size_t(y) * row;
    std::uint32_t most = 0;
    for (std::size_t i = 0; i < row; ++i) {
      std::uint32_t bits;
      std::memcpy(&bits, p + i, 4);
      most = std::max(most, bits & kExponent);
    }
    if (most != kExponent) continue;
    for (std::size_t i = 0; i < row; ++i) {
      if (!std::isfinite(p[i])) {
        x_out = int(i / std::size_t(c));
        y_out = y;
        return true;
      }
    }
  }
  return false;
}

}  // namespace

LightMask::LightMask(Image image, const MaskFrame& frame, const GoboControls& gobo, const std::string& name)
    : frame_(frame), gobo_(gobo), fingerprint_(std::make_shared<Fingerprint>()) {
  if (image.empty()) throw Error("light mask '" + name + "' is empty");
  // Grey (1 channel; 2: grey + alpha) stays grey, colour keeps R, G, B: the alpha and any
  // further channels are dropped in place (pixel i's kept values move to i * keep, never
  // past a value not yet moved).
  const int c = image.channels;
  const int keep = c >= 3 ? 3 : 1;
  if (c != keep) {
    float* p = image.pixels.data();
    const std::size_t n = std::size_t(image.width) * std::size_t(image.height);
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < keep; ++k) p[i * std::size_t(keep) + std::size_t(k)] = p[i * std::size_t(c) + std::size_t(k)];
    }
    image.pixels.resize(n * std::size_t(keep));
    image.channels = keep;
  }
  image.channel_names.clear();
  image_ = std::move(image);
  int x = 0, y = 0;
  if (first_non_finite(image_, x, y)) {
    throw Error("light mask '" + name + "' has a non-finite value at pixel (" + std::to_string(x) + ", " +
                std::to_string(y) + ")");
  }
  lookup_ = MaskLookup(frame, gobo, image_.width, image_.height);
}

LightMask::LightMask(Grey8Image image, const MaskFrame& frame, const GoboControls& gobo, const std::string& name)
    : frame_(frame), gobo_(gobo), fingerprint_(std::make_shared<Fingerprint>()) {
  if (image.empty()) throw Error("light mask '" + name + "' is empty");
  CHIARO_CHECK(image.pixels.size() == std::size_t(image.width) * std::size_t(image.height));
  image_.width = image.width;
  image_.height = image.height;
  image_.channels = 1;
  grey8_ = std::move(image.pixels);
  lookup_ = MaskLookup(frame, gobo, image_.width, image_.height);
}

std::uint64_t LightMask::fingerprint() const {
  Fingerprint& fp = *fingerprint_;
  std::call_once(fp.once, [this, &fp] {
    // What at() depends on: the pixels, the frame and the gobo controls, word by word: two
    // floats of the RGB image (a grey texel as three equal channels) a word.
    std::uint64_t h = 0x6a09e667f3bcc908ULL ^ std::uint64_t(image_.width) ^ (std::uint64_t(image_.height) << 32);
    auto mix = [&h](std::uint64_t w) {
      h ^= w + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
      h *= 0xbf58476d1ce4e5b9ULL;
      h ^= h >> 31;
    };
    auto bits = [](const float* p) {
      std::uint32_t a = 0;
      std::memcpy(&a, p, 4);
      return std::uint64_t(a);
    };
    auto mix_floats = [&](const float* p, std::size_t n) {
      for (std::size_t i = 0; i < n; i += 2) mix(bits(p + i) | (i + 1 < n ? bits(p + i + 1) << 32 : 0));
    };
    if (image_.channels == 3) {
      mix_floats(image_.pixels.data(), image_.pixels.size());
    } else {
      // Grey a, b as RGB: a a | a b | b b; an odd last texel: a a | a 0.
      const std::size_t n = std::size_t(image_.width) * std::size_t(image_.height);
      std::size_t i = 0;
      for (; i + 1 < n; i += 2) {
        const float ga = grey(i), gb = grey(i + 1);
        const std::uint64_t a = bits(&ga), b = bits(&gb);
        mix(a | (a << 32));
        mix(a | (b << 32));
        mix(b | (b << 32));
      }
      if (i < n) {
        const float ga = grey(i);
        const std::uint64_t a = bits(&ga);
        mix(a | (a << 32));
        mix(a);
      }
    }
    const MaskFrame& frame = frame_;
    const GoboControls& gobo = gobo_;
    const float fr[] = {frame.centre.x, frame.centre.y, frame.centre.z, frame.right.x, frame.right.y, frame.right.z,
                        frame.up.x, frame.up.y, frame.up.z, frame.forward.x, frame.forward.y, frame.forward.z,
                        frame.width, frame.height, gobo.density, float(gobo.invert), float(int(gobo.wrap)),
                        gobo.offset_u, gobo.offset_v, gobo.rotation, gobo.scale, gobo.tint.x, gobo.tint.y, gobo.tint.z};
    mix_floats(fr, sizeof fr / sizeof fr[0]);
    if (gobo.filter != GoboControls::Filter::Bilinear) mix(0x6e656172657374ULL);  // "nearest" (bilinear: as before)
    fp.value = h;
  });
  return fp.value;
}

MaskLookup::MaskLookup(const MaskFrame& frame, const GoboControls& gobo, int width, int height)
    : frame_(frame), gobo_(gobo), width_(width), height_(height) {
  CHIARO_CHECK(width >= 1 && height >= 1);
  const float r = gobo.rotation * kPiF / 180.0f;
  cos_r_ = std::cos(r);
  sin_r_ = std::sin(r);
}

int MaskLookup::wrap_index(int i, int n) const {
  switch (gobo_.wrap) {
    case GoboControls::Wrap::Repeat:
      return ((i % n) + n) % n;
    case GoboControls::Wrap::Mirror: {
      const int period = 2 * n;
      const int m = ((i % period) + period) % period;
      return m < n ? m : period - 1 - m;
    }
    default:
      return std::clamp(i, 0, n - 1);
  }
}

void MaskLookup::position_uv(float u, float v, float& mu, float& mv) const {
  // Undo the gobo's offset, rotation and scale (in world units, so non-square planes
  // rotate without shearing).
  const float cx = (u - 0.5f - gobo_.offset_u) * frame_.width;
  const float cy = -(v - 0.5f - gobo_.offset_v) * frame_.height;  // y up
  const float rx = (cos_r_ * cx + sin_r_ * cy) / gobo_.scale;
  const float ry = (-sin_r_ * cx + cos_r_ * cy) / gobo_.scale;
  mu = rx / frame_.width + 0.5f;
  mv = 0.5f - ry / frame_.height;
}

MaskFootprint MaskLookup::footprint_uv(float u, float v) const {
  float mu, mv;
  position_uv(u, v, mu, mv);
  MaskFootprint f;
  if (gobo_.wrap == GoboControls::Wrap::Black && !(mu >= 0 && mu <= 1 && mv >= 0 && mv <= 1)) return f;
  const int w = width_, h = height_;
  if (gobo_.filter == GoboControls::Filter::Nearest) {
    // The texel [x, x + 1) x [y, y + 1) holding the point (u = 1 exactly: the last one).
    const float fx = std::floor(mu * float(w)), fy = std::floor(mv * float(h));
    const float lim = 4.0f * float(1 << 30);  // keeps the int conversion defined far off the plane
    const int x = wrap_index(int(std::clamp(fx, -lim, lim)), w), y = wrap_index(int(std::clamp(fy, -lim, lim)), h);
    f.count = 1;
    f.index[0] = y * w + x;
    f.weight[0] = 1;
    return f;
  }
  const float x = mu * float(w) - 0.5f, y = mv * float(h) - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const int x0 = int(fx0), y0 = int(fy0);
  f.fx = x - fx0;
  f.fy = y - fy0;
  const int xa = wrap_index(x0, w), xb = wrap_index(x0 + 1, w), ya = wrap_index(y0, h), yb = wrap_index(y0 + 1, h);
  f.count = 4;
  f.index[0] = ya * w + xa;
  f.index[1] = ya * w + xb;
  f.index[2] = yb * w + xa;
  f.index[3] = yb * w + xb;
  f.weight[0] = (1 - f.fx) * (1 - f.fy);
  f.weight[1] = f.fx * (1 - f.fy);
  f.weight[2] = (1 - f.fx) * f.fy;
  f.weight[3] = f.fx * f.fy;
  return f;
}

MaskFootprint MaskLookup::footprint(Vec3 p) const {
  float u, v;
  frame_.project(p, u, v);
  return footprint_uv(u, v);
}

Vec3 LightMask::at_uv(float u, float v) const {
  const MaskFootprint f = lookup_.footprint_uv(u, v);
  Vec3 m;
  if (f.count == 0) {
    m = Vec3{0, 0, 0};
  } else if (f.count == 1) {
    m = texel(f.index[0]);
  } else {
    // Bilinear, in the order the weights' products would round differently: as before.
    const float fx = f.fx, fy = f.fy;
    const Vec3 a = texel(f.index[0]), b = texel(f.index[1]), c = texel(f.index[2]), d = texel(f.index[3]);
    m = (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
  }
  if (gobo_.invert) m = Vec3{1 - m.x, 1 - m.y, 1 - m.z};
  const float k = gobo_.density;
  m = Vec3{1 - k * (1 - m.x), 1 - k * (1 - m.y), 1 - k * (1 - m.z)};
  return m * gobo_.tint;
}

Vec3 LightMask::at(Vec3 p) const {
  float u, v;
  frame_.project(p, u, v);
  return at_uv(u, v);
}

LightMask load_light_mask(const std::string& path, const Sun& sun) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error("light mask '" + path + "' is a folder, not an image");
  if (!std::filesystem::exists(path, ec)) throw Error("light mask '" + path + "': no such file");
  // An 8-bit grey PNG (soften's and pattern's masks) stays bytes: 1 byte a texel, no float
  // image and no conversion pass (at 8192^2: 64 MB instead of 256).
  Grey8Image grey;
  if (read_grey8_png(path, grey)) {
    const double aspect = plane_aspect(sun, grey.width, grey.height, path);
    return LightMask(std::move(grey), mask_frame(sun, aspect), sun.gobo, path);
  }
  Image image = read_image(path);
  const double aspect = plane_aspect(sun, image.width, image.height, path);
  return LightMask(std::move(image), mask_frame(sun, aspect), sun.gobo, path);
}

void MaskLookup::lookup_position(Vec3 p, float& mu, float& mv) const {
  float u, v;
  frame_.project(p, u, v);
  position_uv(u, v, mu, mv);
  if (gobo_.filter == GoboControls::Filter::Nearest) {
    // The centre of the one texel the look-up reads, so a nearest STMap reads that texel.
    const MaskFootprint f = footprint_uv(u, v);
    if (f.count == 1) {
      mu = (float(f.index[0] % width_) + 0.5f) / float(width_);
      mv = (float(f.index[0] / width_) + 0.5f) / float(height_);
    }
    return;
  }
  auto fold = [this](float t, int n) {
    switch (gobo_.wrap) {
      case GoboControls::Wrap::Repeat:
        return t - std::floor(t);
      case GoboControls::Wrap::Mirror: {
        const float m = t - 2.0f * std::floor(0.5f * t);
        return m > 1.0f ? 2.0f - m : m;
      }
      case GoboControls::Wrap::Black:
        return t;
      default:
        return std::clamp(t, 0.5f / float(n), 1.0f - 0.5f / float(n));
    }
  };
  mu = fold(mu, width_);
  mv = fold(mv, height_);
}

}  // namespace chiaro::render
