// The extension module behind the `gainsched` Python package (python/gainsched/__init__.py
// re-exports it with the environment and spaces written in Python).
#include "bindings.hpp"
#include "gainsched/version.hpp"

PYBIND11_MODULE(_gainsched, m) {
  m.doc() = "gainsched's engine: experiments, plants, closed loops, training, environments";
  m.attr("__version__") = gs::kVersion;
  gs::python::bind_errors(m);
  gs::python::bind_plant(m);
  gs::python::bind_experiment(m);
  gs::python::bind_environment(m);
}
