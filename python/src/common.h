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

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/error.h"
#include "chiaro/core/image.h"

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

/// Copies a float32 array (H x W or H x W x C, any layout or dtype numpy can convert) into
/// an Image; `what` names the argument in messages. Throws chiaro::Error (Input) on another
/// number of dimensions, an empty array, too many channels or pixels.
Image array_to_image(const py::handle& array, const std::string& what);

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
/// the call stops within one unit. After the call, rethrow() (with the GIL) raises it.
class SignalJob {
 public:
  SignalJob() {
    job_.cancel = &token_;
    job_.progress = [this](double, std::string_view) {
      py::gil_scoped_acquire gil;
      if (!error_ && PyErr_CheckSignals() != 0) {
        error_.emplace();  // fetches the Python error
        token_.request();
      }
    };
  }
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
