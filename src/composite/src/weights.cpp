#include "chiaro/composite/weights.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "chiaro/core/colour.h"
#include "chiaro/core/error.h"
#include "chiaro/core/huge_pages.h"

namespace chiaro {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// The mask's RGB at pixel i (grey and grey+alpha read as R = G = B; alpha ignored).
Rgb mask_rgb(const Image& m, std::size_t i) {
  const float* p = m.pixels.data() + i * std::size_t(m.channels);
  if (m.channels < 3) return {p[0], p[0], p[0]};
  return {p[0], p[1], p[2]};
}

float dist2(const Rgb& a, const Rgb& b) {
  const float d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
  return d0 * d0 + d1 * d1 + d2 * d2;
}

// Squared distance from p to the segment a-b.
float segment_dist2(const Rgb& p, const Rgb& a, const Rgb& b) {
  Rgb ab{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, ap{p[0] - a[0], p[1] - a[1], p[2] - a[2]};
  const float len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
  float t = len2 > 0.0f ? (ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / len2 : 0.0f;
  t = std::clamp(t, 0.0f, 1.0f);
  return dist2(p, {a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]});
}

std::string num(long v) { return std::to_string(v); }

std::string tol_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void require_size(const std::vector<Image>& weights, int width, int height) {
  for (const Image& w : weights) CHIARO_CHECK(w.width == width && w.height == height && w.channels == 1);
}

// Resizes a multi-channel image of weights to width x height and clamps negative
// values (the filter's ringing) to 0; splits it into 1-channel maps.
std::vector<Image> split_resized(const Image& stacked, int width, int height) {
  const Image r = resize_image(stacked, width, height);
  const int n = r.channels;
  std::vector<Image> maps;
  for (int k = 0; k < n; ++k) maps.push_back(make_large_image(width, height, 1));
  const std::size_t count = std::size_t(width) * height;
  for (std::size_t i = 0; i < count; ++i) {
    for (int k = 0; k < n; ++k) maps[std::size_t(k)].pixels[i] = std::max(0.0f, r.pixels[i * n + std::size_t(k)]);
  }
  return maps;
}

// The 1-D squared Euclidean distance transform (Felzenszwalb & Huttenlocher, "Distance
// Transforms of Sampled Functions", 2012) of f[0], f[stride], ... (n samples), in place:
// f(q) = min_p ((q - p)^2 + f(p)), +inf samples being no source. d, v, z: scratch.
// Double precision: squares of coordinates up to 2^15 need more than a float's 24 bits.
void distance_1d(float* f, std::size_t stride, int n, std::vector<double>& d, std::vector<int>& v,
                 std::vector<double>& z) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  d.resize(std::size_t(n));
  v.resize(std::size_t(n));
  z.resize(std::size_t(n) + 1);
  auto at = [&](int q) { return double(f[std::size_t(q) * stride]); };
  int k = -1;
  for (int q = 0; q < n; ++q) {
    const double fq = at(q);
    if (fq == inf) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -inf;
      z[1] = inf;
      continue;
    }
    double s;
    for (;;) {
      const int p = v[std::size_t(k)];
      s = ((fq + double(q) * q) - (at(p) + double(p) * p)) / (2.0 * double(q - p));
      if (s > z[std::size_t(k)]) break;
      --k;  // z[0] = -inf: never below 0
    }
    v[std::size_t(++k)] = q;
    z[std::size_t(k)] = s;
    z[std::size_t(k) + 1] = inf;
  }
  if (k < 0) return;  // no source on this line: all stay +inf
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[std::size_t(j) + 1] < double(q)) ++j;
    const int p = v[std::size_t(j)];
    d[std::size_t(q)] = double(q - p) * double(q - p) + at(p);
  }
  for (int q = 0; q < n; ++q) f[std::size_t(q) * stride] = float(d[std::size_t(q)]);
}

}  // namespace

std::vector<Rgb> parse_mask_colours(const std::string& text, const std::string& option) {
  std::vector<Rgb> colours;
  std::size_t start = 0;
  for (int item = 1;; ++item) {
    const std::size_t comma = text.find(',', start);
    const std::string part = trim(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (part.empty()) {
      throw Error(option + " '" + text + "': item " + std::to_string(item) +
                  " is empty (expected \"#rrggbb,#rrggbb,...\")");
    }
    const Rgb c = parse_colour(part, option + " item " + std::to_string(item));
    const Rgb colour{c[0], c[1], c[2]};
    // Two exposures of one colour: every pixel of it would pick the first, so the second
    // could never show (it was reported later as pixels of an unlisted colour).
    for (std::size_t j = 0; j < colours.size(); ++j) {
      if (colours[j] == colour) {
        throw Error(option + " '" + text + "': items " + std::to_string(j + 1) + " and " + std::to_string(item) +
                    " are the same colour " + colour_text(colour) + " (each exposure needs its own colour)");
      }
    }
    colours.push_back(colour);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return colours;
}

std::vector<Rgb> default_mask_colours(int count) {
  static const Rgb kPalette[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0},
                                        {1, 0, 1}, {0, 1, 1}, {1, 1, 1}, {0, 0, 0}};
  constexpr int kSize = int(sizeof kPalette / sizeof kPalette[0]);
  if (count > kSize) {
    throw Error("there are " + std::to_string(count) + " exposures but only " + std::to_string(kSize) +
                " default mask colours: give mask_colors");
  }
  return {kPalette, kPalette + std::max(0, count)};
}

std::string colour_text(const Rgb& colour) {
  char buf[8];
  auto byte = [](float v) { return int(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", byte(colour[0]), byte(colour[1]), byte(colour[2]));
  return buf;
}

IndexMaskLabels classify_index_mask(const Image& mask, const std::vector<Rgb>& colours, double tolerance) {
  CHIARO_CHECK(!colours.empty() && colours.size() <= 255);
  IndexMaskLabels out;
  out.width = mask.width;
  out.height = mask.height;
  const std::size_t count = std::size_t(mask.width) * mask.height;
  out.label.resize(count);
  const float tol2 = float(tolerance * tolerance);
  const std::size_t n = colours.size();
  for (std::size_t i = 0; i < count; ++i) {
    const Rgb p = mask_rgb(mask, i);
    std::size_t best = 0;
    float best_d = dist2(p, colours[0]);
    for (std::size_t k = 1; k < n; ++k) {
      const float d = dist2(p, colours[k]);
      if (d < best_d) best_d = d, best = k;
    }
    out.label[i] = static_cast<unsigned char>(best);
    if (best_d <= tol2) continue;
    bool on_edge = false;  // an antialiased blend of two listed colours?
    for (std::size_t a = 0; a < n && !on_edge; ++a) {
      for (std::size_t b = a + 1; b < n && !on_edge; ++b) on_edge = segment_dist2(p, colours[a], colours[b]) <= tol2;
    }
    if (on_edge) continue;
    if (out.unlisted++ == 0) {
      out.first_x = int(i % std::size_t(mask.width));
      out.first_y = int(i / std::size_t(mask.width));
      out.first_colour = p;
    }
  }
  return out;
}

std::vector<Image> index_mask_weights(const Image& mask, const std::string& name,
                                      const std::vector<Rgb>& colours, double tolerance, int width,
                                      int height) {
  const IndexMaskLabels labels = classify_index_mask(mask, colours, tolerance);
  if (labels.unlisted > 0) {
    std::string list;
    for (const Rgb& c : colours) list += (list.empty() ? "" : ",") + colour_text(c);
    throw Error("mask '" + name + "': " + num(labels.unlisted) + " pixel(s) match none of the mask colours " + list +
                " (farther than " + tol_text(tolerance) + "), the first at (" +
                num(labels.first_x) + ", " + num(labels.first_y) + ") is " + colour_text(labels.first_colour));
  }
  const std::size_t n = colours.size(), count = labels.label.size();
  if (mask.width == width && mask.height == height) {
    std::vector<Image> maps;
    for (std::size_t k = 0; k < n; ++k) maps.push_back(make_large_image(width, height, 1));
    for (std::size_t i = 0; i < count; ++i) maps[labels.label[i]].pixels[i] = 1.0f;
    return maps;
  }
  Image stacked(mask.width, mask.height, int(n), 0.0f);
  for (std::size_t i = 0; i < count; ++i) stacked.pixels[i * n + labels.label[i]] = 1.0f;
  std::vector<Image> maps = split_resized(stacked, width, height);
  normalise_weights(maps, "mask '" + name + "'");
  return maps;
}

std::vector<Image> grey_mask_weights(const std::vector<Image>& masks, const std::string& what, int width,
                                     int height) {
  std::vector<Image> maps;
  for (const Image& m : masks) {
    Image grey(m.width, m.height, 1);
    const std::size_t count = std::size_t(m.width) * m.height;
    for (std::size_t i = 0; i < count; ++i) {
      const float* p = m.pixels.data() + i * std::size_t(m.channels);
      grey.pixels[i] = m.channels < 3 ? p[0] : (p[0] + p[1] + p[2]) / 3.0f;
    }
    if (grey.width == width && grey.height == height) {
      for (float& v : grey.pixels) v = std::max(0.0f, v);
      maps.push_back(std::move(grey));
    } else {
      maps.push_back(std::move(split_resized(grey, width, height)[0]));
    }
  }
  normalise_weights(maps, what);
  return maps;
}

void normalise_weights(std::vector<Image>& weights, const std::string& what) {
  if (weights.empty()) return;
  const int width = weights[0].width, height = weights[0].height;
  require_size(weights, width, height);
  const std::size_t count = std::size_t(width) * height;
  long zero = 0;
  int x0 = width, x1 = -1, y0 = height, y1 = -1, fx = -1, fy = -1;
  for (std::size_t i = 0; i < count; ++i) {
    float sum = 0.0f;
    for (const Image& w : weights) sum += std::max(0.0f, w.pixels[i]);
    if (!(sum > 1e-6f)) {
      const int x = int(i % std::size_t(width)), y = int(i / std::size_t(width));
      if (zero++ == 0) fx = x, fy = y;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      continue;
    }
    const float inv = 1.0f / sum;
    for (Image& w : weights) w.pixels[i] = std::max(0.0f, w.pixels[i]) * inv;
  }
  if (zero > 0) {
    throw Error(what + ": the weights sum to zero at " + num(zero) + " pixel(s) of the " + num(width) + "x" +
                num(height) + " output, within x " + num(x0) + ".." + num(x1) + ", y " + num(y0) + ".." + num(y1) +
                " (first at (" + num(fx) + ", " + num(fy) + "))");
  }
}

std::vector<int> unblended_exposures(const std::vector<Image>& weights, double transition) {
  if (weights.empty()) return {};
  const int width = weights[0].width, height = weights[0].height;
  require_size(weights, width, height);
  const std::size_t count = std::size_t(width) * height;
  constexpr float kOne = 1.0f - 1e-4f;
  // Each pixel's exposure of weight 1, or -1 (a mixed pixel: on an edge itself).
  std::vector<int> label(count, -1);
  std::vector<bool> present(weights.size(), false);
  for (std::size_t i = 0; i < count; ++i) {
    for (std::size_t k = 0; k < weights.size(); ++k) {
      if (weights[k].pixels[i] >= kOne) {
        label[i] = int(k);
        present[k] = true;
        break;
      }
    }
  }
  // Per exposure: the squared distance to the nearest pixel that is not all k; a pixel
  // of k farther than `transition` from every such pixel keeps its label.
  const float t2 = float(transition * transition);
  std::vector<int> out(count, -1);
  std::vector<float> dist(count);
  std::vector<double> d, z;
  std::vector<int> v;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    if (!present[k]) continue;
    for (std::size_t i = 0; i < count; ++i) dist[i] = label[i] == int(k) ? std::numeric_limits<float>::infinity() : 0.0f;
    for (int y = 0; y < height; ++y) distance_1d(dist.data() + std::size_t(y) * width, 1, width, d, v, z);
    for (int x = 0; x < width; ++x) distance_1d(dist.data() + x, std::size_t(width), height, d, v, z);
    for (std::size_t i = 0; i < count; ++i) {
      if (label[i] == int(k) && dist[i] > t2) out[i] = int(k);
    }
  }
  return out;
}

}  // namespace chiaro
