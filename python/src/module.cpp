// The extension module behind the `gainsched` Python package (python/gainsched/__init__.py
// re-exports it with the environment and spaces written in Python).
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "gainsched/random.hpp"
#include "gainsched/version.hpp"

PYBIND11_MODULE(_gainsched, m) {
  m.doc() = "gainsched's engine: experiments, plants, closed loops, training, environments";
  m.attr("__version__") = gs::kVersion;
  gs::python::bind_errors(m);
  gs::python::bind_plant(m);
  gs::python::bind_experiment(m);
  gs::python::bind_environment(m);
  gs::python::bind_linear_analysis(m);
  gs::python::bind_estimation(m);
  m.def(
      "derive_seed",
      [](std::uint64_t seed, const std::vector<std::uint64_t>& at) {
        switch (at.size()) {
          case 0:
            return gs::derive_seed(seed, {});
          case 1:
            return gs::derive_seed(seed, {at[0]});
          case 2:
            return gs::derive_seed(seed, {at[0], at[1]});
          case 3:
            return gs::derive_seed(seed, {at[0], at[1], at[2]});
          case 4:
            return gs::derive_seed(seed, {at[0], at[1], at[2], at[3]});
          default:
            throw pybind11::value_error("derive_seed takes at most 4 coordinates");
        }
      },
      pybind11::arg("seed"), pybind11::arg("coordinates"),
      R"doc(The engine's seed of the random stream at `coordinates` under `seed`.

evaluate's rollout r has derive_seed(seed, [r]): with it a Python loop reproduces the engine's
noise.

Args:
    seed (int): the base seed (0 to 2**64 - 1).
    coordinates (list of int): at most 4 coordinates.

Returns:
    int: the derived seed.

Raises:
    ValueError: more than 4 coordinates.
)doc");
}
