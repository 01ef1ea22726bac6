// Uses chiaro from an installed prefix: writes and reads an image (so the image module is
// found and loaded from that prefix), resizes it, and prints the module's path.
#include <chiaro/core/error.h>
#include <chiaro/core/image.h>
#include <chiaro/core/image_module.h>

#include <cmath>
#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer OUT.png\n");
    return 2;
  }
  try {
    if (chiaro::image_module_loaded()) {
      std::fprintf(stderr, "the image module was loaded before any image call\n");
      return 1;
    }
    chiaro::Image image(4, 2, 1);
    for (int x = 0; x < 4; ++x) image.at(x, 1) = 1.0f;
    chiaro::write_image(argv[1], image);
    const chiaro::Image back = chiaro::read_image(argv[1]);
    if (back.width != 4 || back.height != 2 || back.channels != 1 || back.at(2, 0) != 0.0f || back.at(2, 1) != 1.0f) {
      std::fprintf(stderr, "read back the wrong pixels\n");
      return 1;
    }
    const chiaro::Image small = chiaro::resize_image(back, 2, 1);
    if (small.width != 2 || std::fabs(small.at(0, 0) - 0.5f) > 0.05f) {
      std::fprintf(stderr, "resize gave %g\n", double(small.at(0, 0)));
      return 1;
    }
    std::printf("module=%s\n", chiaro::image_module_path().c_str());
    return 0;
  } catch (const chiaro::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
