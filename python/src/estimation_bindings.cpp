// gainsched.estimate(experiment, trajectory, ...): `gainsched analyze estimate` from Python
// (gainsched/engine/analysis/estimation_replay.hpp): an estimator replayed on a recorded
// trajectory.csv, returning the summary.json dict and the columns with their `<name>_hat` ones.

#include <cstdint>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "gainsched/config.hpp"
#include "gainsched/engine/analysis/estimation_replay.hpp"

namespace gs::python {

void bind_estimation(py::module_& m) {
  m.def(
      "estimate",
      [](const SharedExperiment& experiment, const std::string& trajectory,
         const std::string& estimator, const std::string& settings,
         const std::vector<std::string>& measure, const std::vector<double>& sensor_noise,
         std::uint64_t seed, const std::string& scenario) {
        EstimationRequest request;
        request.estimator = estimator;
        if (!settings.empty())
          request.settings = ConfigNode::parse(settings, "estimator settings");
        request.measurements = measurement_model(*experiment, measure, sensor_noise);
        request.seed = seed;
        request.scenario = scenario;
        const EstimationReplay replay =
            replay_estimator(*experiment, read_trajectory_csv(trajectory), request);
        py::dict columns;
        const auto& t = replay.trajectory;
        for (std::size_t c = 0; c < t.columns().size(); ++c) {
          std::vector<double> values(t.rows());
          for (std::size_t r = 0; r < t.rows(); ++r)
            values[r] = t.at(r, c);
          columns[py::str(t.columns()[c])] = values;
        }
        py::dict out;
        out["summary"] = py::module_::import("json").attr("loads")(replay.summary.dump());
        out["columns"] = columns;
        return out;
      },
      py::arg("experiment"), py::arg("trajectory"), py::arg("estimator") = "ekf",
      py::arg("settings") = "", py::arg("measure") = std::vector<std::string>{},
      py::arg("sensor_noise") = std::vector<double>{}, py::arg("seed") = 1,
      py::arg("scenario") = "",
      "An estimator replayed on the recorded trajectory.csv `trajectory` (as `gainsched analyze "
      "estimate`): `settings` is the estimator's settings as YAML text, `measure` the measured "
      "states (default: every state) and `sensor_noise` their noise standard deviations. Returns "
      "{'summary': the summary.json dict, 'columns': {name: list}} with a '<name>_hat' column "
      "per estimated variable.");
}

}  // namespace gs::python
