// chiaro Python module — images in and out (chiaro/core/image.h).
#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/core/image_module.h"
#include "common.h"

namespace chiaro::py_binding {

namespace {

PixelDepth parse_depth(const std::string& depth) {
  if (depth == "auto") return PixelDepth::Auto;
  if (depth == "uint8") return PixelDepth::UInt8;
  if (depth == "uint16") return PixelDepth::UInt16;
  if (depth == "float") return PixelDepth::Float;
  throw Error("write_image: depth = \"" + depth + "\" is not one of: auto, uint8, uint16, float");
}

}  // namespace

void init_images(py::module_& m) {
  m.def(
      "read_image",
      [](const std::string& path) {
        Image image;
        {
          py::gil_scoped_release release;
          image = read_image(path);
        }
        return image_to_array(std::move(image));
      },
      py::arg("path"),
      "read_image(path) -> numpy.ndarray\n\n"
      "Reads a PNG, JPEG, TIFF or OpenEXR file as float32: shape (H, W) for one channel, (H, W, C)\n"
      "otherwise. 8/16-bit files map to [0, 1] without colour conversion; EXR values are linear.\n"
      "The array views memory chiaro allocated (no copy). Raises chiaro.InputError naming the path\n"
      "for a missing, unsupported, truncated or oversized file. Channel names: read_image_header().");
  m.def(
      "read_image_header",
      [](const std::string& path) {
        ImageHeader h;
        {
          py::gil_scoped_release release;
          h = read_image_header(path);
        }
        py::dict d;
        d["format"] = h.format;
        d["width"] = h.width;
        d["height"] = h.height;
        d["channels"] = h.channels;
        d["is_float"] = h.is_float;
        d["channel_names"] = h.channel_names;
        d["exposure_time"] = h.exposure_time;
        return d;
      },
      py::arg("path"),
      "read_image_header(path) -> dict\n\n"
      "The header of an image file without decoding its pixels: format, width, height, channels,\n"
      "is_float, channel_names, exposure_time (seconds, 0 if absent).");
  m.def(
      "write_image",
      [](const std::string& path, const py::handle& array, const std::string& depth,
         const std::vector<std::string>& channel_names) {
        Image image = array_to_image(array, "write_image: image");
        const PixelDepth d = parse_depth(depth);
        if (!channel_names.empty() && int(channel_names.size()) != image.channels) {
          throw Error("write_image: " + std::to_string(channel_names.size()) + " channel names for " +
                      std::to_string(image.channels) + " channels");
        }
        image.channel_names = channel_names;
        py::gil_scoped_release release;
        write_image(path, image, d);
      },
      py::arg("path"), py::arg("image"), py::arg("depth") = "auto", py::arg("channel_names") = std::vector<std::string>{},
      "write_image(path, image, depth='auto', channel_names=[])\n\n"
      "Writes a float array (H, W) or (H, W, C); the format follows the extension (.png, .exr,\n"
      ".tif, .jpg). depth: 'auto' (PNG 8-bit, EXR float), 'uint8', 'uint16' or 'float'. Integer\n"
      "formats clamp to [0, 1]. The write is atomic, and the same array gives the same bytes as\n"
      "the chiaro CLI writes. Raises chiaro.InputError / chiaro.FileError with the CLI's message.");
  m.def(
      "resize_image",
      [](const py::object& array, int width, int height) {
        Image image = array_to_image(array, "resize_image: image");
        const bool grey = py::array::ensure(array) && py::array::ensure(array).ndim() == 2;
        if (width < 1 || height < 1) throw Error("resize_image: width and height must be at least 1");
        Image out;
        {
          py::gil_scoped_release release;
          out = resize_image(image, width, height);
        }
        return image_to_array(std::move(out), grey);
      },
      py::arg("image"), py::arg("width"), py::arg("height"),
      "resize_image(image, width, height) -> numpy.ndarray\n\n"
      "Resamples with OpenImageIO's filtered resize (properly low-passed when minifying).");
  m.def(
      "value_channel",
      [](const py::handle& array) {
        Image image = array_to_image(array, "value_channel: image");
        return image_to_array(value_channel(image));
      },
      py::arg("image"),
      "value_channel(image) -> numpy.ndarray (H, W)\n\n"
      "The guide's reduction of an image: HSV value max(R, G, B), clamped to [0, 1] (a 1- or\n"
      "2-channel image is grey + alpha; alpha and channels past the third are ignored).");
  m.def(
      "builtin_guide",
      [](int width, int height) {
        if (width < 1 || height < 1) throw Error("builtin_guide: width and height must be at least 1");
        return image_to_array(builtin_guide(width, height));
      },
      py::arg("width") = 512, py::arg("height") = 512,
      "builtin_guide(width=512, height=512) -> numpy.ndarray (H, W)\n\n"
      "The built-in guide sketch ('builtin:ellipse') at any size.");
  m.def(
      "image_module_path",
      [] {
        std::string path;
        {
          py::gil_scoped_release unlocked;
          path = image_module_path();
        }
        return path;
      },
      "image_module_path() -> str\n\n"
      "Loads the image module libchiaro_imageio.so (OpenImageIO) if it is not loaded yet and\n"
      "returns the path it was loaded from (a host that ships the module beside the extension,\n"
      "e.g. the Blender add-on, checks it is its own copy). FileError when it cannot be found.");
}

}  // namespace chiaro::py_binding
