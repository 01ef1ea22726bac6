// chiaro Python module — composite (chiaro/composite): exposures blended under a painted mask,
// as `chiaro composite`, with the result as a numpy array (linear light).
#include "chiaro/composite/composite.h"

#include <algorithm>

#include "chiaro/composite/linear_image.h"
#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "common.h"

namespace chiaro::py_binding {

namespace {


/// One input: a path, or an array (`name` stands for it in messages).
struct Input {
  std::string name;
  py::object array;  ///< None for a path
};

/// The items of `o`: a path, or a list of paths and arrays (`what` names the keyword).
std::vector<Input> inputs_of(const py::object& o, const char* what) {
  std::vector<Input> out;
  if (o.is_none()) return out;
  if (is_path(o)) return {{path_arg(o, what), py::none()}};
  if (py::isinstance<py::array>(o)) {
    throw Error(std::string("composite: ") + what + " must be a list of images (paths or arrays), not one array");
  }
  try {
    for (const py::handle p : o) {
      const std::size_t i = out.size();
      if (is_path(p)) {
        out.push_back({path_arg(p, std::string(what) + "[" + std::to_string(i) + "]"), py::none()});
      } else {
        out.push_back({std::string(what) + "[" + std::to_string(i) + "]", py::reinterpret_borrow<py::object>(p)});
      }
    }
  } catch (const py::error_already_set&) {
    throw Error(std::string("composite: ") + what + " must be a list of images (paths or arrays)");
  }
  return out;
}

std::vector<std::string> names_of(const std::vector<Input>& in) {
  std::vector<std::string> out;
  for (const Input& i : in) out.push_back(i.name);
  return out;
}

bool any_array(const std::vector<Input>& in) {
  return std::any_of(in.begin(), in.end(), [](const Input& i) { return !i.array.is_none(); });
}

}  // namespace

void init_composite(py::module_& m) {
  m.def(
      "composite",
      [](const py::object& exposures, const py::object& mask, const py::object& mask_colors, double mask_tolerance,
         const py::object& weights, const std::string& blend, double feather, int levels, double transition,
         bool normalize_exposure, const py::object& output, int depth, const py::object& context,
         const py::object& threads) {
        CompositeParams p;
        const std::vector<Input> exposure_in = inputs_of(exposures, "exposures"), weight_in = inputs_of(weights, "weights");
        const bool mask_array = !mask.is_none() && !is_path(mask);
        p.exposures = names_of(exposure_in);
        if (!mask.is_none()) p.mask = mask_array ? "mask" : path_arg(mask, "mask");
        p.weights = names_of(weight_in);
        const bool in_memory = mask_array || any_array(exposure_in) || any_array(weight_in);
        if (!mask_colors.is_none()) {
          if (p.mask.empty()) throw Error("mask_colors needs mask (an index mask)");
          std::string text;
          if (PyUnicode_Check(mask_colors.ptr())) {
            text = mask_colors.cast<std::string>();
          } else {
            for (const py::handle c : mask_colors) text += (text.empty() ? "" : ",") + py::str(c).cast<std::string>();
          }
          p.mask_colours = parse_mask_colours(text, "mask_colors");
        }
        p.mask_tolerance = mask_tolerance;
        p.blend = parse_blend_mode(blend, "blend");
        p.feather = feather;
        p.levels = levels;
        p.transition = transition;
        p.normalize_exposure = normalize_exposure;
        p.validate();
        std::string out_path;
        if (!output.is_none()) {
          out_path = path_arg(output, "output");
          const std::string ext = lower_extension(out_path);
          if (ext != ".png" && ext != ".exr" && ext != ".tif" && ext != ".tiff" && ext != ".jpg" && ext != ".jpeg") {
            throw Error("output '" + out_path + "': use a .png, .exr, .tif or .jpg file");
          }
          if (depth != 8 && depth != 16) throw Error("depth = " + std::to_string(depth) + ": expected 8 or 16");
          std::vector<NamedPath> inputs{{"mask", mask_array ? std::string() : p.mask}};
          for (std::size_t i = 0; i < exposure_in.size(); ++i) {
            const Input& e = exposure_in[i];
            inputs.push_back({"exposures[" + std::to_string(i) + "]", e.array.is_none() ? e.name : std::string()});
          }
          for (std::size_t i = 0; i < weight_in.size(); ++i) {
            const Input& w = weight_in[i];
            inputs.push_back({"weights[" + std::to_string(i) + "]", w.array.is_none() ? w.name : std::string()});
          }
          require_distinct_files(inputs, {{"output", out_path}});
          require_writable(out_path);
        }
        const std::shared_ptr<ExecutionContext> ctx = context_for(context, threads);
        // Arrays are copied (with the GIL); paths among them are read as composite_files would.
        std::vector<Image> exposure_images, weight_images;
        Image mask_image;
        if (in_memory) {
          for (const Input& e : exposure_in) {
            if (e.array.is_none()) {
              py::gil_scoped_release release;
              exposure_images.push_back(read_linear_image(e.name, ctx->pool()));
            } else {
              exposure_images.push_back(array_to_image(e.array, e.name));
            }
          }
          if (!p.mask.empty()) {
            mask_image = mask_array ? array_to_image(mask, "mask") : read_image(p.mask);
          }
          for (const Input& w : weight_in) {
            weight_images.push_back(w.array.is_none() ? read_image(w.name) : array_to_image(w.array, w.name));
          }
        }
        Image result;
        SignalJob sj;
        try {
          py::gil_scoped_release release;
          result = in_memory ? composite_images(p, exposure_images, &mask_image, weight_images, *ctx, sj.job())
                             : composite_files(p, *ctx, sj.job());
          if (!out_path.empty()) {
            write_linear_image(out_path, result, depth == 16 ? PixelDepth::UInt16 : PixelDepth::UInt8, ctx->pool());
          }
        } catch (const Error&) {
          sj.rethrow();  // Ctrl-C: KeyboardInterrupt rather than the library's Interrupted
          throw;
        }
        sj.rethrow();
        return image_to_array(std::move(result));
      },
      py::arg("exposures"), py::kw_only(), py::arg("mask") = py::none(), py::arg("mask_colors") = py::none(),
      py::arg("mask_tolerance") = 0.1, py::arg("weights") = py::none(), py::arg("blend") = "pyramid",
      py::arg("feather") = 0.0, py::arg("levels") = 0, py::arg("transition") = 16.0,
      py::arg("normalize_exposure") = false, py::arg("output") = py::none(), py::arg("depth") = 8,
      py::arg("context") = py::none(), py::arg("threads") = py::none(),
      "composite(exposures, *, mask=None, mask_colors=None, mask_tolerance=0.1, weights=None,\n"
      "          blend='pyramid', feather=0.0, levels=0, transition=16.0, normalize_exposure=False,\n"
      "          output=None, depth=8, context=None, threads=None) -> numpy.ndarray\n\n"
      "Blends exposures of one scene (at least two, one size: image paths, or arrays (H, W) or\n"
      "(H, W, C) in linear light, as an EXR holds) under a painted mask, as `chiaro composite`;\n"
      "the keywords are its flags with the same defaults and messages, naming the keywords\n"
      "(arrays are named exposures[i], mask, weights[i] in them; masks as arrays hold a mask\n"
      "file's stored values):\n"
      "mask, an index mask with one colour per exposure (mask_colors: '#rrggbb,...' or a list,\n"
      "default red, green, blue, yellow, magenta, cyan, white, black; mask_tolerance, RGB\n"
      "distance in [0, 2]), or weights, one grey weight mask per exposure; blend 'pyramid'\n"
      "(multi-band) or 'alpha'; feather, sigma in px of a blur of the weights [0, 1000]; levels,\n"
      "pyramid reductions (0 = auto) [0, 30]; transition, px around an index mask's edges within\n"
      "which exposures blend (0 = unbounded) [0, 10000]; normalize_exposure, scale by EXIF\n"
      "ExposureTime relative to the first. Blending is in linear light (8/16-bit files decoded\n"
      "from sRGB, EXR as it is). Returns the linear result, (H, W) or (H, W, C) float32: the values\n"
      "of the CLI's `-o out.exr`. output: also write it there as the CLI's -o does (.exr linear\n"
      "float, .png/.tif/.jpg sRGB at depth 8 or 16), atomically, never over an input. Bad input\n"
      "raises chiaro.InputError with the CLI's message, before any pixel is blended. The GIL is\n"
      "released; Ctrl-C stops it between exposures (KeyboardInterrupt).");
}

}  // namespace chiaro::py_binding
