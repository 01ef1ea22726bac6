// chiaro Python module — chiaro.Context (chiaro/core/context.h).
#include <mutex>

#include "common.h"

namespace chiaro::py_binding {

namespace {
std::shared_ptr<ExecutionContext> g_default;  // made on first use; lives until the process exits
std::mutex g_default_mutex;
}  // namespace

std::shared_ptr<ExecutionContext> context_for(const py::object& context, const py::object& threads) {
  if (!context.is_none()) return context.cast<std::shared_ptr<ExecutionContext>>();
  if (!threads.is_none()) {
    const int n = int(int_arg(threads, "threads", 0, ThreadPool::kMaxThreads));
    py::gil_scoped_release release;
    return std::make_shared<ExecutionContext>(n);
  }
  std::lock_guard<std::mutex> lock(g_default_mutex);
  if (!g_default) g_default = std::make_shared<ExecutionContext>(0);
  return g_default;
}

void init_context(py::module_& m) {
  py::class_<ExecutionContext, std::shared_ptr<ExecutionContext>>(
      m, "Context",
      "Context(threads=0)\n\n"
      "An execution context: the pool of threads chiaro's stages run on (threads in all, the\n"
      "calling thread included; 0 = all cores). Pass one as context= to every stage so that a\n"
      "host runs them with no more threads than it gave; without it, stages share one\n"
      "module-wide context of all cores (threads= makes a private one). Stages keep their\n"
      "context alive. Two stages on one context may run from two Python threads: they take\n"
      "turns for the workers. chiaro never changes process-wide thread limits.")
      .def(py::init([](const py::object& threads) {
             const int n = int(int_arg(threads, "Context: threads", 0, ThreadPool::kMaxThreads));
             py::gil_scoped_release release;
             return std::make_shared<ExecutionContext>(n);
           }),
           py::arg("threads") = 0)
      .def_property_readonly("threads", &ExecutionContext::threads, "Threads in all (pool workers + the caller).")
      .def("__repr__", [](const ExecutionContext& c) { return "Context(threads=" + std::to_string(c.threads()) + ")"; });
  m.def(
      "default_context", []() { return context_for(py::none(), py::none()); },
      "default_context() -> Context\n\nThe module-wide context stages use when given none (all cores).");
}

}  // namespace chiaro::py_binding
