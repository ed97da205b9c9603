// `gainsched run` and `gainsched analyze` from Python: a study's policies and test rollouts, the
// steady states over the analysis sweep, and the gain matrix with its RGA and pairing.
#include <filesystem>

#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "gainsched/engine/analysis/steady_state.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"

namespace gs::python {

namespace {

namespace fs = std::filesystem;

py::dict run(const SharedExperiment& experiment, std::optional<std::size_t> seeds,
             const std::string& budget, std::size_t threads, const py::object& log,
             const py::object& out) {
  const auto section = experiment->document().find("run");
  if (!section)
    throw ConfigError(fmt::format("experiment '{}' has no run: section", experiment->name()));
  StudyPlan plan = parse_study_plan(*section, *experiment);
  check_threads(threads);
  if (seeds) {
    plan.seeds = *seeds;
    check_study_limits(plan, fmt::format("seeds={}", plan.seeds));
  }
  plan.budget = budget;
  const StudyLog say = [&log](const std::string& line) {
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0)
      throw py::error_already_set();
    if (!log.is_none())
      log(line);
  };
  const std::optional<fs::path> folder =
      out.is_none() ? std::nullopt : std::optional<fs::path>(out.cast<fs::path>());
  if (folder)
    check_write_target(*folder, WriteTarget::folder);  // before the study's work
  StudyResult result;
  StudyReport report;
  {
    py::gil_scoped_release release;
    result = run_study(*experiment, plan, threads, say);
    if (folder) {
      create_folder(*folder);
      write_study(*experiment, result, *folder, say);
    }
    report = study_report(*experiment, result);
  }
  py::list policies;
  for (const auto& p : result.policies) {
    py::dict policy;
    policy["controller"] = p.controller;
    policy["seed_index"] = p.seed_index;
    policy["training_seed"] = p.training_seed;
    policy["trained"] = p.trained;
    policy["parameters"] =
        py::array_t<double>(static_cast<py::ssize_t>(p.parameters.size()), p.parameters.data());
    policy["best_cost"] = p.trained ? py::cast(p.training.best_cost) : py::object(py::none());
    policies.append(policy);
  }
  py::list evaluations;
  for (const auto& e : result.evaluations) {
    py::dict evaluation;
    evaluation["controller"] = e.controller;
    evaluation["seed_index"] = e.seed_index;
    evaluation["scenario"] = e.scenario;
    evaluation["rewards"] = e.rewards;
    evaluation["mean_reward"] = e.mean_reward;
    evaluation["failed_reps"] = e.failed_reps;
    evaluation["reward_reps"] = e.reward_reps;
    evaluation["drawn_parameters"] = e.drawn_parameters;
    evaluations.append(evaluation);
  }
  py::dict dict;
  dict["policies"] = policies;
  dict["evaluations"] = evaluations;
  dict["seconds"] = result.seconds;
  dict["summary"] = py::module_::import("json").attr("loads")(report.summary.dump());
  dict["summary_md"] = report.markdown;
  // summary.json's own keys, where a robustness study looks first ({} without a drawn plant).
  for (const char* key : {"robustness", "drawn_parameters"}) {
    dict[key] =
        report.summary.contains(key) ? py::object(dict["summary"][key]) : py::object(py::dict());
  }
  return dict;
}

py::dict steady_states(const Experiment& experiment) {
  const SteadyStateAnalysis analysis = analysis_settings(experiment).steady_state;
  std::vector<SweepPoint> points;
  {
    py::gil_scoped_release release;
    points = sweep_steady_states(experiment.plant(), analysis.initial_state, analysis.conditions,
                                 analysis.sweep, analysis.options, analysis.continuation);
  }
  const Plant& plant = experiment.plant();
  const auto rows = static_cast<py::ssize_t>(points.size());
  py::dict columns;
  for (std::size_t i = 0; i < plant.input_count(); ++i) {
    py::array_t<double> column(rows);
    for (py::ssize_t r = 0; r < rows; ++r)
      column.mutable_data()[r] = points[static_cast<std::size_t>(r)].inputs[i];
    columns[py::str(plant.inputs()[i].name)] = column;
  }
  for (std::size_t i = 0; i < plant.state_count(); ++i) {
    py::array_t<double> column(rows);
    for (py::ssize_t r = 0; r < rows; ++r)
      column.mutable_data()[r] = points[static_cast<std::size_t>(r)].result.state[i];
    columns[py::str(plant.states()[i].name)] = column;
  }
  py::array_t<bool> converged(rows);
  for (py::ssize_t r = 0; r < rows; ++r)
    converged.mutable_data()[r] = points[static_cast<std::size_t>(r)].result.converged;
  columns["converged"] = converged;
  return columns;
}

py::dict rga(const Experiment& experiment) {
  const RgaAnalysis analysis = analysis_settings(experiment).rga;
  const Plant& plant = experiment.plant();
  GainMatrix gains;
  {
    py::gil_scoped_release release;
    gains = gain_matrix(plant, analysis.initial_state, analysis.conditions, analysis.gains,
                        analysis.options);
  }
  const Eigen::MatrixXd relative = relative_gain_array(gains.gain);
  py::dict dict;
  std::vector<std::string> outputs;
  std::vector<std::string> inputs;
  for (std::size_t i : analysis.gains.outputs)
    outputs.push_back(plant.states()[i].name);
  for (std::size_t j : analysis.gains.inputs)
    inputs.push_back(plant.inputs()[j].name);
  dict["outputs"] = outputs;
  dict["inputs"] = inputs;
  dict["gain"] = gains.gain;
  dict["rga"] = relative;
  std::vector<std::string> pairing;
  for (std::size_t column : suggest_pairing(relative))
    pairing.push_back(inputs[column]);
  dict["pairing"] = pairing;
  dict["operating_point"] = gains.operating_point.state;
  return dict;
}

}  // namespace

void add_study_methods(py::class_<Experiment, SharedExperiment>& experiment) {
  experiment
      .def("run", &run, py::arg("seeds") = py::none(), py::arg("budget") = "",
           py::arg("threads") = 0, py::arg("log") = py::none(), py::arg("out") = py::none(),
           R"doc(The run: section's study, as `gainsched run`.

Every controller of run.controllers trained for every seed (one without training: evaluated
as configured, once), every policy tested on every test scenario with common random numbers.

Args:
    seeds (int or None): training seeds per controller; None: run.seeds (--seeds).
    budget (str): the training budget of every trained controller; "" for the full one
        (--budget).
    threads (int): evaluation threads; 0: every core (--threads).
    log (callable or None): called with each progress line (str).
    out (str, os.PathLike or None): a folder for the command's files (summary.json, summary.md,
        metrics/, learning_curves.csv, trajectories/, policies/, plots/); None writes nothing.

Returns:
    dict: "policies" (per controller and seed: controller, seed_index, training_seed, trained,
    parameters as a NumPy array, best_cost or None), "evaluations" (per policy and scenario:
    controller, seed_index, scenario, rewards, mean_reward, failed_reps, reward_reps: the
    rollout of each reward, drawn_parameters: per rollout the plant it drew, empty rows when
    the scenario draws none), "robustness" (per controller and test scenario that draws its
    plant: rollouts, median, p10, worst, failed, failed_share, violated, violated_share, as
    summary.json; {} without one), "drawn_parameters" (per such scenario: "names" and
    "rollouts", the plant of each rollout, the same for every controller and seed),
    "seconds", and the report the command writes: "summary" (summary.json's document:
    test_reward per controller and scenario with median, mean, min, max and per_seed,
    optimal_bound, metrics_median, controller_statistics, training, ...) and "summary_md"
    (summary.md's text, without its list of plots).

Raises:
    ConfigError: no run: section, seeds of 0 or above the limits, threads above the limit.
    IntegrationError: an integration failed outside what failure_cost absorbs.
    PluginError: a plugin could not be loaded or misbehaved.
    KeyboardInterrupt: Ctrl-C, between trainings and evaluations.
)doc")
      .def("steady_states", &steady_states,
           R"doc(The analysis: section's steady-state sweep, as `gainsched analyze steady-state`.

Returns:
    dict: steady_states.csv's columns: every input and every state (NumPy arrays of float) and
    "converged" (a NumPy array of bool), one row per sweep point.

Raises:
    ConfigError: the analysis: section is invalid, or the plant has no derivatives (a plant with
        its own solver).
)doc")
      .def(
          "rga", &rga,
          R"doc(The analysis: section's gain matrix, RGA and suggested pairing, as `gainsched analyze rga`.

Returns:
    dict: "outputs" and "inputs" (names), "gain" (the steady-state gain matrix, outputs x
    inputs, NumPy), "rga" (the relative gain array), "pairing" (per output, the suggested
    input's name) and "operating_point" (the steady state the gains are taken at).

Raises:
    ConfigError: the analysis: section is invalid, or the plant has no derivatives.
)doc");
}

}  // namespace gs::python
