// The engine's exception types as Python exceptions of the same names and hierarchy, so that a
// caller can tell bad input (ConfigError, with its file:line:col message) from a failed
// integration or a misbehaving plugin.
#include "bindings.hpp"
#include "gainsched/error.hpp"

namespace gs::python {

void bind_errors(py::module_& m) {
  // Registered base first: pybind11 tries the most recently registered translator first.
  auto error = py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
  error.attr("__doc__") =
      "Every error of the engine (a RuntimeError); the message says what failed.";
  py::register_exception<ConfigError>(m, "ConfigError", error.ptr()).attr("__doc__") =
      "Bad input: an experiment file, a setting or an argument; the message starts "
      "file:line:col: key.path: for a file's value, names the argument otherwise.";
  py::register_exception<IntegrationError>(m, "IntegrationError", error.ptr()).attr("__doc__") =
      "An integration failed; the message names the scenario, sub-episode, step and state.";
  auto plugin = py::register_exception<PluginError>(m, "PluginError", error.ptr());
  plugin.attr("__doc__") = "A plugin could not be loaded or misbehaved; the message names it.";
  py::register_exception<PluginNotFoundError>(m, "PluginNotFoundError", plugin.ptr())
      .attr("__doc__") = "No plugin of that name or path (the message lists where it looked).";
  py::register_exception<PluginKindError>(m, "PluginKindError", plugin.ptr()).attr("__doc__") =
      "The library is a plugin of another kind (a plant where a controller was named, ...).";
  py::register_exception<PluginAbiError>(m, "PluginAbiError", plugin.ptr()).attr("__doc__") =
      "The plugin was built for another framework ABI version: rebuild it.";
  py::register_exception<PluginFailure>(m, "PluginFailure", plugin.ptr()).attr("__doc__") =
      "A plugin threw or broke its contract (non-finite derivatives, wrong sizes, ...).";
}

}  // namespace gs::python
