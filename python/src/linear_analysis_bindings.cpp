// gainsched.linear_analysis(experiment, controller, at): `gainsched analyze linear` from Python
// (gainsched/engine/design/linear_analysis.hpp), the same dict linear.json holds.

#include <map>
#include <string>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "gainsched/engine/design/linear_analysis.hpp"

namespace gs::python {

void bind_linear_analysis(py::module_& m) {
  m.def(
      "linear_analysis",
      [](const SharedExperiment& experiment, const std::string& controller,
         const std::map<std::string, double>& at) {
        const auto analysis = design::analyse_controller_at(*experiment, controller, at);
        return py::module_::import("json").attr("loads")(
            design::controller_linear_json(*experiment, analysis));
      },
      py::arg("experiment"), py::arg("controller"), py::arg("at"),
      "The linear analysis of a PID-type controller's loops at the operating point where each "
      "controlled variable of its loops rests at at[name] (as `gainsched analyze linear`): a dict "
      "with the operating point, per loop the gains, gain margin, phase margin (deg), delay "
      "margin, sensitivity peak Ms and closed-loop stability ('margins'; None for a margin "
      "without a crossover), and the step responses of the sampled plant and closed loop.");
}

}  // namespace gs::python
