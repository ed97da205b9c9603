// The engine's exception types as Python exceptions of the same names and hierarchy, so that a
// caller can tell bad input (ConfigError, with its file:line:col message) from a failed
// integration or a misbehaving plugin.
#include "bindings.hpp"
#include "gainsched/error.hpp"

namespace gs::python {

void bind_errors(py::module_& m) {
  // Registered base first: pybind11 tries the most recently registered translator first.
  auto error = py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
  py::register_exception<ConfigError>(m, "ConfigError", error.ptr());
  py::register_exception<IntegrationError>(m, "IntegrationError", error.ptr());
  auto plugin = py::register_exception<PluginError>(m, "PluginError", error.ptr());
  py::register_exception<PluginNotFoundError>(m, "PluginNotFoundError", plugin.ptr());
  py::register_exception<PluginKindError>(m, "PluginKindError", plugin.ptr());
  py::register_exception<PluginAbiError>(m, "PluginAbiError", plugin.ptr());
  py::register_exception<PluginFailure>(m, "PluginFailure", plugin.ptr());
}

}  // namespace gs::python
