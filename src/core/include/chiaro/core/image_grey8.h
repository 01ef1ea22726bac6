// chiaro — an 8-bit grey PNG kept as its bytes (a light mask: 1 byte a pixel in memory
// instead of read_image's 4-byte float, and no conversion pass).
#pragma once

#include <string>
#include <vector>

namespace chiaro {

/// A one-channel image of 8-bit samples, row-major from the top-left pixel.
struct Grey8Image {
  int width = 0;
  int height = 0;
  std::vector<unsigned char> pixels;  ///< width * height samples
  bool empty() const { return pixels.empty(); }
};

/// The float read_image gives for the 8-bit sample v: OpenImageIO's conversion, v x (1/255)
/// in float (not v / 255, which differs in the last bit for 126 of the 256 values).
inline float grey8_value(unsigned char v) { return float(v) * (1.0f / 255.0f); }

/// If `path` is a one-channel 8-bit PNG, reads its samples into `out` and returns true;
/// otherwise returns false having read no pixels (read it with read_image). The file is
/// checked as read_image checks it, with the same errors (chiaro::Error naming the path).
bool read_grey8_png(const std::string& path, Grey8Image& out);

}  // namespace chiaro
