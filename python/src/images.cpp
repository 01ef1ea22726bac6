// chiaro Python module — images in and out (chiaro/core/image.h).
#include "chiaro/composite/linear_image.h"
#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/pattern/params.h"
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
      [](const py::object& path_object, bool colour) {
        const std::string path = path_arg(path_object, "read_image: path");
        const std::shared_ptr<ExecutionContext> ctx = colour ? context_for(py::none(), py::none()) : nullptr;
        Image image;
        {
          py::gil_scoped_release release;
          image = colour ? read_linear_image(path, ctx->pool()) : read_image(path);
        }
        return image_to_array(std::move(image));
      },
      py::arg("path"), py::kw_only(), py::arg("colour") = false,
      "read_image(path, *, colour=False) -> numpy.ndarray\n\n"
      "Reads a PNG, JPEG, TIFF or OpenEXR file as float32: shape (H, W) for one channel, (H, W, C)\n"
      "otherwise. colour=False (a data image: guide, mask, weights, region): the stored values,\n"
      "8/16-bit mapped to [0, 1] (/ 255, / 65535). colour=True (a colour image: beauty, exposure,\n"
      "composite): linear light, 8/16-bit files decoded from sRGB (alpha as stored), float files\n"
      "as they are -- as `chiaro composite` reads its exposures.\n"
      "The array views memory chiaro allocated (no copy). Raises chiaro.InputError naming the path\n"
      "for a missing, unsupported, truncated or oversized file. Channel names: read_image_header().");
  m.def(
      "read_image_header",
      [](const py::object& path_object) {
        const std::string path = path_arg(path_object, "read_image_header: path");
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
      [](const py::object& path_object, const py::handle& array, const std::string& depth,
         const std::vector<std::string>& channel_names, bool colour) {
        const std::string path = path_arg(path_object, "write_image: path");
        Image image = array_to_image(array, "write_image: image", false);
        const PixelDepth d = parse_depth(depth);
        if (!channel_names.empty() && int(channel_names.size()) != image.channels) {
          throw Error("write_image: " + std::to_string(channel_names.size()) + " channel names for " +
                      std::to_string(image.channels) + " channels");
        }
        image.channel_names = channel_names;
        const std::shared_ptr<ExecutionContext> ctx = colour ? context_for(py::none(), py::none()) : nullptr;
        py::gil_scoped_release release;
        if (colour) {
          write_linear_image(path, std::move(image), d, ctx->pool());
        } else {
          write_image(path, image, d);
        }
      },
      py::arg("path"), py::arg("image"), py::arg("depth") = "auto", py::arg("channel_names") = std::vector<std::string>{},
      py::kw_only(), py::arg("colour") = false,
      "write_image(path, image, depth='auto', channel_names=[], *, colour=False)\n\n"
      "Writes an array (H, W) or (H, W, C); the format follows the extension (.png, .exr,\n"
      ".tif, .jpg). depth: 'auto' (PNG 8-bit, EXR float), 'uint8', 'uint16' or 'float'. Integer\n"
      "formats clamp to [0, 1]. colour=False (a data image: guide, mask, weights, region): the\n"
      "values as they are (0.5 -> byte 128). colour=True (a colour image in linear light: beauty,\n"
      "exposure, composite): sRGB-encoded in 8/16-bit files (alpha as it is), linear in float\n"
      "files -- as `chiaro composite -o` writes, so read_image(colour=True) and composite read it\n"
      "back. The write is atomic, and the same array gives the same bytes as the chiaro CLI\n"
      "writes. Raises chiaro.InputError / chiaro.FileError with the CLI's message.");
  m.def(
      "resize_image",
      [](const py::object& array, const py::object& width_object, const py::object& height_object) {
        const int width = int(int_arg(width_object, "resize_image: width", 1, kMaxImagePixels));
        const int height = int(int_arg(height_object, "resize_image: height", 1, kMaxImagePixels));
        if (std::int64_t(width) * height > kMaxImagePixels) {
          throw Error("resize_image: " + std::to_string(width) + "x" + std::to_string(height) + " pixels; at most " +
                      std::to_string(kMaxImagePixels));
        }
        Image image = array_to_image(array, "resize_image: image");
        const bool grey = image.channels == 1 && py::array::ensure(array) && py::array::ensure(array).ndim() == 2;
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
      [](const py::object& width, const py::object& height) {
        const int w = int(int_arg(width, "builtin_guide: width", 1, PatternParams::kMaxSize));
        const int h = int(int_arg(height, "builtin_guide: height", 1, PatternParams::kMaxSize));
        Image out;
        {
          py::gil_scoped_release release;
          out = builtin_guide(w, h);
        }
        return image_to_array(std::move(out));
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
