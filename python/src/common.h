// chiaro Python module — shared helpers of the binding sources (not installed).
//
// Ownership: arrays returned to Python view memory owned by a heap copy of the chiaro
// object (an Image, a std::vector) that a capsule, the array's base, frees when the last
// array viewing it goes. Arrays passed in are read while the call runs and never kept.
// GIL: every function that runs a chiaro stage releases the GIL for the stage's work and
// takes it back only to call Python (callbacks) and to poll for Ctrl-C.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/error.h"
#include "chiaro/core/image.h"
#include "chiaro/core/overrides.h"

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace chiaro::py_binding {

namespace py = pybind11;

/// One call at a time on an object whose calls release the GIL: while a guard holds `flag`,
/// a second thread calling in gets chiaro.Error(`refusal`) instead of a data race.
class BusyGuard {
 public:
  BusyGuard(std::atomic<bool>& flag, const char* refusal) : flag_(flag) {
    if (flag_.exchange(true)) throw Error(refusal);
  }
  ~BusyGuard() { flag_.store(false); }
  BusyGuard(const BusyGuard&) = delete;
  BusyGuard& operator=(const BusyGuard&) = delete;

 private:
  std::atomic<bool>& flag_;
};

/// A float32 C-contiguous array: pybind11 converts (copies) only when the input is not one.
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

/// Moves `image` to the heap and returns an array viewing its pixels (H x W when it has
/// one channel, H x W x C otherwise); the array's base owns the image.
py::array image_to_array(Image&& image, bool squeeze_single_channel = true);

/// Copies an image array (H x W or H x W x C, any layout) into a float32 Image; `what` names
/// the argument in messages. Integer arrays are normalised as OpenImageIO reads integer
/// files: uint8 / 255, uint16 / 65535 (bool: 0 and 1); other integer dtypes are refused
/// (their scale is unknown). Lists of numbers are values as they are. Throws chiaro::Error
/// (Input) on another number of dimensions, an empty array, too many channels or pixels,
/// another dtype, or (with `require_finite`) a value that is not finite (NaN, infinity).
Image array_to_image(const py::handle& array, const std::string& what, bool require_finite = true);

/// A path argument: a str or an os.PathLike giving one; raises TypeError naming `what`.
std::string path_arg(const py::handle& o, const std::string& what);

/// Whether `o` is a path (a str or an os.PathLike object).
bool is_path(const py::handle& o);

/// An integer argument in [min, max]: TypeError naming `what` for a non-integer (a float,
/// a bool, None), chiaro.InputError (a ValueError) naming it out of range.
long long int_arg(const py::handle& o, const std::string& what, long long min, long long max);

/// A seed argument: an integer in [0, 2^64 - 1] (errors as int_arg).
std::uint64_t seed_arg(const py::handle& o, const std::string& what);

/// A number argument (int or float), finite, in [min, max]: errors as int_arg.
double number_arg(const py::handle& o, const std::string& what, double min, double max);

/// Triangles (M, 3) of vertex indices into `vertex_count` vertices: an integer array or
/// nested lists of ints (floats are refused, not truncated); every index in
/// [0, vertex_count). Throws chiaro::Error naming `what` and the first bad triangle.
std::vector<std::array<std::uint32_t, 3>> triangle_rows(const py::handle& o, const std::string& what,
                                                        std::size_t vertex_count);

/// What a Python callback returned, as "stop?": None and False continue, True stops
/// (numpy booleans too); anything else raises TypeError naming `what`.
bool callback_stops(const py::handle& result, const std::string& what);

/// Python keyword arguments as a section's overrides (chiaro/core/parameters.h): bool, int
/// (to 2^64 - 1), float, str; None is left out (the default). Other types throw
/// chiaro::Error (Input) naming "<source>: section.key". `source` names them in messages.
ParamOverrides kwargs_to_overrides(const py::dict& kwargs, const std::string& section, const std::string& source);

/// Builds the TOML table { section: { key: value, ... } } from Python keyword arguments:
/// bool, int, float, str, lists of them and lists of dicts (arrays of tables). Other
/// types throw chiaro::Error (Input) naming "<source>: section.key".
toml::table kwargs_to_toml(const py::dict& kwargs, const std::string& section, const std::string& source);

/// The context a stage runs on: `context` (a chiaro.Context) when given, else a private one
/// of `threads` threads when that is not None, else the module-wide context (all cores,
/// made on first use). Stages keep the shared_ptr, so a context outlives its stages.
std::shared_ptr<ExecutionContext> context_for(const py::object& context, const py::object& threads);

/// A Job for a long library call made with the GIL released: its progress callback (on
/// the calling thread, between units of work) takes the GIL briefly and polls for Ctrl-C;
/// a KeyboardInterrupt (or any exception a signal handler raised) requests the token, so
/// the call stops within one unit (and within one step of a unit where the library calls
/// Job::check_in). After the call, rethrow() (with the GIL) raises it.
/// `callback` (None or callable(fraction, message) -> None | bool): called with the GIL at
/// every progress report; True stops the call (chiaro.Interrupted), an exception from it
/// stops it and is raised.
class SignalJob {
 public:
  explicit SignalJob(py::object callback = py::none(), std::string what = "progress")
      : callback_(std::move(callback)), what_(std::move(what)) {
    job_.cancel = &token_;
    job_.progress = [this](double fraction, std::string_view message) {
      py::gil_scoped_acquire gil;
      if (error_) return;
      if (!callback_.is_none()) {
        try {
          if (callback_stops(callback_(fraction, std::string(message)), what_)) token_.request();
        } catch (py::error_already_set& e) {
          error_.emplace(std::move(e));
          token_.request();
          return;
        } catch (const std::exception& e) {
          PyErr_SetString(PyExc_TypeError, e.what());
          error_.emplace();
          token_.request();
          return;
        }
      }
      poll_signals();
    };
    job_.poll = [this] {  // between the passes of a unit (e.g. each FFT pass of a blur)
      py::gil_scoped_acquire gil;
      if (!error_) poll_signals();
    };
  }
  SignalJob(const SignalJob&) = delete;
  SignalJob& operator=(const SignalJob&) = delete;
  const Job& job() const { return job_; }
  CancelToken& token() { return token_; }
  bool interrupted() const { return error_.has_value(); }
  /// Raises the stored Python error, if any (needs the GIL).
  void rethrow() {
    if (error_) {
      py::error_already_set e = std::move(*error_);
      error_.reset();
      throw e;
    }
  }

 private:
  void poll_signals() {  // with the GIL
    if (PyErr_CheckSignals() != 0) {
      error_.emplace();  // fetches the Python error
      token_.request();
    }
  }

  py::object callback_;
  std::string what_;
  CancelToken token_;
  Job job_;
  std::optional<py::error_already_set> error_;
};

/// Polls for Ctrl-C: needs the GIL. Returns false (and leaves the Python error set) when
/// a signal handler raised.
bool check_signals();

void init_errors(py::module_& m);
void init_context(py::module_& m);
void init_images(py::module_& m);
void init_pattern(py::module_& m);
void init_soften(py::module_& m);
void init_material(py::module_& m);
void init_render(py::module_& m);
void init_composite(py::module_& m);
void init_parameters(py::module_& m);

}  // namespace chiaro::py_binding
