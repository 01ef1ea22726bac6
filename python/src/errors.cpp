// chiaro Python module — exceptions: chiaro::Error reaches Python as a chiaro.Error subclass.
#include <Python.h>

#include "chiaro/core/error.h"
#include "common.h"

namespace chiaro::py_binding {

namespace {

PyObject* g_error = nullptr;
PyObject* g_input_error = nullptr;
PyObject* g_file_error = nullptr;
PyObject* g_interrupted = nullptr;
PyObject* g_internal_error = nullptr;

PyObject* new_exception(py::module_& m, const char* name, const char* doc, py::tuple bases) {
  const std::string qualified = std::string("chiaro.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (!cls) throw py::error_already_set();
  m.add_object(name, py::handle(cls));  // add_object takes its own reference
  return cls;  // the module-wide reference is kept for the process's life
}

}  // namespace

void init_errors(py::module_& m) {
  g_error = new_exception(m, "Error",
                          "Base class of every error chiaro raises; str(e) is the message the chiaro CLI prints\n"
                          "(it names the file, the key or the argument).",
                          py::make_tuple(py::handle(PyExc_Exception)));
  g_input_error = new_exception(m, "InputError",
                                "Bad input: an argument, a parameter or an input file's content (the CLI's exit code 2).\n"
                                "Also a ValueError.",
                                py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError)));
  g_file_error = new_exception(m, "FileError",
                               "Reading or writing failed on a valid path (the CLI's exit code 3). Also an OSError.",
                               py::make_tuple(py::handle(g_error), py::handle(PyExc_OSError)));
  g_interrupted = new_exception(m, "Interrupted", "A long call was cancelled (chiaro's own cancellation).",
                                py::make_tuple(py::handle(g_error)));
  g_internal_error = new_exception(m, "InternalError", "A broken internal invariant: a bug in chiaro. Also a RuntimeError.",
                                   py::make_tuple(py::handle(g_error), py::handle(PyExc_RuntimeError)));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyObject* cls = e.kind() == ErrorKind::Io ? g_file_error
                      : e.kind() == ErrorKind::Interrupted ? g_interrupted
                                                           : g_input_error;
      PyErr_SetString(cls, e.what());
    } catch (const InternalError& e) {
      PyErr_SetString(g_internal_error, e.what());
    }
  });
}

}  // namespace chiaro::py_binding
