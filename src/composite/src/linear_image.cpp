#include "chiaro/composite/linear_image.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "chiaro/core/colour.h"
#include "chiaro/core/colour_image.h"

namespace chiaro {

namespace {

const std::vector<float>& decode_table() {
  static const std::vector<float> table = [] {
    std::vector<float> t(65536);
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = float(srgb_to_linear(double(i) / 65535.0));
    return t;
  }();
  return table;
}

template <typename Fn>
void for_pixels(Image& image, ThreadPool& pool, const Fn& fn) {
  const std::size_t count = std::size_t(image.width) * image.height;
  const std::size_t chunks = std::min<std::size_t>(count, std::size_t(8 * pool.size()));
  pool.parallel_for(chunks, [&](std::size_t k, int) {
    const std::size_t a = count * k / chunks, b = count * (k + 1) / chunks;
    for (std::size_t i = a; i < b; ++i) fn(image.pixels.data() + i * std::size_t(image.channels));
  });
}

float decode_value(float encoded) {
  const float v = std::clamp(encoded, 0.0f, 1.0f);
  const float scaled = v * 65535.0f;
  const float index = std::nearbyint(scaled);
  // Values on the 16-bit grid (all 8-bit and 16-bit file values) come from the table.
  if (std::fabs(scaled - index) < 1e-3f) return decode_table()[std::size_t(index)];
  return float(srgb_to_linear(double(v)));
}

float encode_value(float linear) {
  return float(linear_to_srgb(double(linear)));
}

}  // namespace

int colour_channels(int channels) { return channels <= 2 ? 1 : 3; }

void decode_srgb(Image& image, ThreadPool& pool) {
  const int cc = colour_channels(image.channels);
  decode_table();  // built once, before the threads read it
  for_pixels(image, pool, [cc](float* p) {
    for (int c = 0; c < cc; ++c) p[c] = decode_value(p[c]);
  });
}

void encode_srgb(Image& image, ThreadPool& pool) {
  const int cc = colour_channels(image.channels), n = image.channels;
  for_pixels(image, pool, [cc, n](float* p) {
    for (int c = 0; c < cc; ++c) p[c] = encode_value(p[c]);
    for (int c = cc; c < n; ++c) p[c] = std::clamp(p[c], 0.0f, 1.0f);
  });
}

Image read_linear_image(const std::string& path, ThreadPool& pool) {
  const bool linear = stored_linear(path);  // the one rule of colour images (colour_image.h)
  Image image = read_image(path);
  if (!linear) decode_srgb(image, pool);
  return image;
}

void write_linear_image(const std::string& path, Image linear, PixelDepth depth, ThreadPool& pool) {
  if (!writes_float_samples(path, depth)) encode_srgb(linear, pool);
  write_image(path, linear, depth);
}

}  // namespace chiaro
