// `gainsched design`, `gainsched analyze operating-points` and `gainsched analyze optimal` from
// Python: the same engine calls with the commands' options as keyword arguments, returning what
// the commands write (report.json as a dict, CSV files as dicts of NumPy columns) and writing
// the same files only when given a folder.
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <nlohmann/json.hpp>

#include "bindings.hpp"
#include "gainsched/engine/design/design_arguments.hpp"
#include "gainsched/engine/design/design_report.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/optimal_control/optimal_bound.hpp"
#include "gainsched/engine/optimal_control/optimal_bound_report.hpp"
#include "gainsched/error.hpp"

namespace gs::python {

namespace {

namespace fs = std::filesystem;

py::object json_to_python(const nlohmann::json& json) {
  return py::module_::import("json").attr("loads")(json.dump());
}

py::array_t<double> numbers(const std::vector<double>& values) {
  return py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
}

/// The folder `out` (None: nowhere) claimed for `files` before any work: each guarded as every
/// writer's target is, and one that exists refused unless `force`. Returns the folder, created.
std::optional<fs::path> claim_folder(const py::object& out,
                                     std::initializer_list<const char*> files, bool force) {
  if (out.is_none())
    return std::nullopt;
  const fs::path folder = py::module_::import("os").attr("fspath")(out).cast<std::string>();
  check_write_target(folder, WriteTarget::folder);
  for (const char* name : files) {
    check_write_target(folder / name, WriteTarget::file);
    if (!force && fs::symlink_status(folder / name).type() != fs::file_type::not_found) {
      throw ConfigError(
          fmt::format("{} exists: pass force=True to replace it", (folder / name).string()));
    }
  }
  create_folder(folder);
  return folder;
}

/// `grid=` as --grid spells it ("LO:HI:N", "v1,v2") or a sequence of numbers, written exactly.
std::string grid_text(const py::object& grid) {
  if (py::isinstance<py::str>(grid))
    return grid.cast<std::string>();
  std::string text;
  for (const auto& value : grid) {
    if (!text.empty())
      text += ",";
    text += fmt::format("{:.17g}", value.cast<double>());
  }
  return text;
}

/// `at=` as repeated --at ("VAR=VALUE" strings) or a dict {VAR: VALUE}.
std::vector<std::string> at_entries(const py::object& at) {
  std::vector<std::string> entries;
  if (py::isinstance<py::dict>(at)) {
    for (const auto& [name, value] : at.cast<py::dict>()) {
      entries.push_back(fmt::format("{}={:.17g}", name.cast<std::string>(), value.cast<double>()));
    }
    return entries;
  }
  if (py::isinstance<py::str>(at))
    return {at.cast<std::string>()};
  for (const auto& entry : at)
    entries.push_back(entry.cast<std::string>());
  return entries;
}

design::DesignArguments arguments(const std::string& controller, const std::string& schedule_on,
                                  const py::object& grid, const py::object& at) {
  design::DesignArguments a;
  a.spelling = design::ArgumentSpelling::python;
  a.controller = controller;
  a.schedule_on = schedule_on;
  a.grid = grid_text(grid);
  a.at = at_entries(at);
  return a;
}

/// operating_points.csv's columns: <state>_sp per controlled state, every input and state, the
/// status, residual, iterations, rcond and problem.
py::dict operating_point_columns(const Plant& plant, const design::OperatingPointProblem& problem,
                                 const std::vector<design::OperatingPoint>& points) {
  const auto rows = static_cast<py::ssize_t>(points.size());
  const auto column = [&](auto value) {
    py::array_t<double> c(rows);
    for (py::ssize_t r = 0; r < rows; ++r)
      c.mutable_data()[r] = value(points[static_cast<std::size_t>(r)]);
    return c;
  };
  py::dict columns;
  for (std::size_t i = 0; i < problem.controlled.size(); ++i) {
    columns[py::str(plant.states()[problem.controlled[i]].name + "_sp")] =
        column([i](const design::OperatingPoint& p) { return p.targets[i]; });
  }
  for (std::size_t j = 0; j < plant.input_count(); ++j) {
    columns[py::str(plant.inputs()[j].name)] =
        column([j](const design::OperatingPoint& p) { return p.inputs[j]; });
  }
  for (std::size_t j = 0; j < plant.state_count(); ++j) {
    columns[py::str(plant.states()[j].name)] =
        column([j](const design::OperatingPoint& p) { return p.state[j]; });
  }
  std::vector<std::string> status;
  std::vector<std::string> why;
  py::array_t<std::int64_t> iterations(rows);
  for (py::ssize_t r = 0; r < rows; ++r) {
    const auto& p = points[static_cast<std::size_t>(r)];
    status.emplace_back(design::to_string(p.status));
    why.push_back(p.problem);
    iterations.mutable_data()[r] = static_cast<std::int64_t>(p.iterations);
  }
  columns["status"] = status;
  columns["residual"] = column([](const design::OperatingPoint& p) { return p.residual; });
  columns["iterations"] = iterations;
  columns["rcond"] = column([](const design::OperatingPoint& p) { return p.reciprocal_condition; });
  columns["problem"] = why;
  return columns;
}

py::dict design(const SharedExperiment& experiment, const std::string& controller,
                const std::string& schedule_on, const py::object& grid, const py::object& at,
                const std::string& rule, const py::object& tau_c, const std::string& response,
                const std::string& optimise, const std::string& optimise_settings,
                std::size_t optimise_evaluations, std::uint64_t optimise_seed,
                double optimise_smoothness, const std::vector<std::string>& thresholds,
                const std::string& name, const py::object& out, bool force) {
  design::DesignArguments a = arguments(controller, schedule_on, grid, at);
  a.rule = rule;
  if (!tau_c.is_none()) {
    a.tau_c = py::isinstance<py::str>(tau_c) ? tau_c.cast<std::string>()
                                             : fmt::format("{:.17g}", tau_c.cast<double>());
  }
  a.response = response;
  a.optimise = optimise;
  a.optimise_settings = optimise_settings;
  a.optimise_evaluations = optimise_evaluations;
  a.optimise_seed = optimise_seed;
  a.optimise_smoothness = optimise_smoothness;
  a.thresholds = thresholds;
  a.name = name;
  const design::DesignRequest request = design::design_request(a);
  design::check_table_name(*experiment, a, request);
  const auto folder = claim_folder(out,
                                   {"controller.yaml", "experiment.yaml", "operating_points.csv",
                                    "local_designs.csv", "report.json"},
                                   force);
  design::GainScheduleDesign result;
  {
    py::gil_scoped_release release;
    if (folder) {
      const fs::path file = experiment->document().file();
      result = design::design_into_folder(*experiment, file, request,
                                          design::designed_table_header(file.string(), a, request),
                                          *folder);
    } else {
      result = design::design_gain_schedule(*experiment, request);
    }
  }
  std::vector<design::OperatingPoint> points;
  for (const auto& designed : result.points)
    points.push_back(designed.point);
  py::dict dict;
  dict["report"] =
      py::module_::import("json").attr("loads")(design::design_report_json(*experiment, result));
  dict["table"] = result.table_yaml;
  dict["breakpoints"] = numbers(result.breakpoints);
  dict["operating_points"] =
      operating_point_columns(experiment->plant(), result.setup.problem, points);
  return dict;
}

py::dict operating_points(const SharedExperiment& experiment, const std::string& controller,
                          const std::string& schedule_on, const py::object& grid,
                          const py::object& at, const py::object& out, bool force) {
  const design::DesignArguments a = design::complete_operating_points_arguments(
      *experiment, arguments(controller, schedule_on, grid, at));
  const design::DesignRequest request = design::design_request(a);
  const auto folder = claim_folder(
      out, {"operating_points.csv", "operating_points.gp", "operating_points.png"}, force);
  const Plant& plant = experiment->plant();
  design::OperatingPointSetup setup;
  std::vector<design::OperatingPoint> points;
  std::string figure_problem;
  {
    py::gil_scoped_release release;
    setup = design::operating_point_setup(*experiment, request);
    points = design::continue_operating_points(plant, setup.problem, setup.base_targets,
                                               setup.scheduled, request.grid, setup.start, {});
    if (folder)
      figure_problem = design::write_operating_points(plant, setup, points, *folder);
  }
  // The command's warnings: each point not found, then the figure's problem.
  for (const auto& point : points) {
    if (point.found())
      continue;
    const std::string text =
        fmt::format("{} = {:g}: {}", plant.states()[setup.problem.controlled[setup.scheduled]].name,
                    point.targets[setup.scheduled], point.problem);
    if (PyErr_WarnEx(PyExc_UserWarning, text.c_str(), 1) != 0)
      throw py::error_already_set();
  }
  if (!figure_problem.empty() && PyErr_WarnEx(PyExc_UserWarning, figure_problem.c_str(), 1) != 0)
    throw py::error_already_set();
  return operating_point_columns(plant, setup.problem, points);
}

py::dict optimal_bound_of(const SharedExperiment& experiment, const std::string& scenario_name,
                          const py::object& out, bool force) {
  const std::string label =
      scenario_name.empty() ? experiment->simulate_defaults().scenario : scenario_name;
  const Scenario& scenario = experiment->scenario(label);
  check_optimal_bound_problem(*experiment, scenario);
  const auto folder = claim_folder(out, {"inputs.csv", "trajectory.csv", "summary.json"}, force);
  OptimalBound bound;
  nlohmann::json summary;
  {
    py::gil_scoped_release release;
    const auto started = std::chrono::steady_clock::now();
    bound = optimal_bound(*experiment, scenario);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    summary =
        optimal_bound_summary(*experiment, experiment->document().file(), label, bound, seconds);
    if (folder)
      write_optimal_bound(*experiment, bound, summary, *folder);
  }
  py::dict dict = json_to_python(summary);
  // inputs.csv's columns.
  const Plant& plant = experiment->plant();
  const std::size_t m = bound.inputs.input_count;
  std::vector<double> sub_episode;
  std::vector<double> step;
  std::vector<std::vector<double>> values(m);
  for (std::size_t i = 0; i < bound.inputs.sub_episodes.size(); ++i) {
    const auto& rows = bound.inputs.sub_episodes[i];
    for (std::size_t k = 0; k < rows.size() / m; ++k) {
      sub_episode.push_back(static_cast<double>(i));
      step.push_back(static_cast<double>(k));
      for (std::size_t j = 0; j < m; ++j)
        values[j].push_back(rows[k * m + j]);
    }
  }
  py::dict inputs;
  inputs["sub_episode"] = py::array_t<double>(numbers(sub_episode)).attr("astype")("int64");
  inputs["step"] = py::array_t<double>(numbers(step)).attr("astype")("int64");
  for (std::size_t j = 0; j < m; ++j)
    inputs[py::str(plant.inputs()[j].name)] = numbers(values[j]);
  dict["inputs"] = inputs;
  py::dict trajectory;
  for (std::size_t c = 0; c < bound.trajectory.columns().size(); ++c) {
    py::array_t<double> column(static_cast<py::ssize_t>(bound.trajectory.rows()));
    for (std::size_t r = 0; r < bound.trajectory.rows(); ++r)
      column.mutable_data()[r] = bound.trajectory.at(r, c);
    trajectory[py::str(bound.trajectory.columns()[c])] = column;
  }
  dict["trajectory"] = trajectory;
  return dict;
}

}  // namespace

void add_design_methods(py::class_<Experiment, SharedExperiment>& experiment) {
  experiment
      .def("design", &design, py::arg("controller"), py::arg("schedule_on"), py::arg("grid"),
           py::arg("at") = py::list(), py::arg("rule") = "simc-pi", py::arg("tau_c") = py::none(),
           py::arg("response") = "linear", py::arg("optimise") = "",
           py::arg("optimise_settings") = "{}", py::arg("optimise_evaluations") = 0,
           py::arg("optimise_seed") = 0, py::arg("optimise_smoothness") = 0.0,
           py::arg("thresholds") = std::vector<std::string>{}, py::arg("name") = "",
           py::arg("out") = py::none(), py::arg("force") = false,
           R"doc(A gain_table controller designed from the model, as `gainsched design`.

Operating points along `grid`, a local model and a fitted process model of every loop at each,
gains by the tuning rule in the conventions of `controller`, and a closed-loop check of each
local design (docs/gain-scheduling.md).

Args:
    controller (str): the experiment's controller with loops: (pid, cirl or gain_table) giving
        the pairing, the PID options and the gain bounds (--controller).
    schedule_on (str): the controlled variable the table is scheduled on (--schedule-on).
    grid (str or sequence of float): its values, "LO:HI:N" (N evenly spaced values), "v1,v2,..."
        or a sequence of numbers (--grid).
    at (dict or list of str): setpoints of the other controlled variables, {"V": 100} or
        ["V=100"] (--at).
    rule (str): the tuning rule, e.g. "simc-pi" (--rule).
    tau_c (float or None): closed-loop time constant of every loop; None: each loop's theta
        (--tau-c).
    response (str): "linear" or "nonlinear": the step response the models are fitted to.
    optimise (str): an optimizer plugin tuning each point's gains on its check from the rule's
        gains; "" for the rule's gains alone (--optimise).
    optimise_settings (str): the optimizer's settings, YAML.
    optimise_evaluations (int): evaluations at each point; 0 for 100 per gain
        (--optimise-evaluations).
    optimise_seed (int): seed of the local optimisation; point p searches with the seed
        derive_seed(optimise_seed, [p]) (--optimise-seed).
    optimise_smoothness (float): weight of the gain jumps between neighbouring breakpoints in
        the local optimisation (--optimise-smoothness).
    thresholds (list of str): verdict thresholds, ["overshoot_failed=150", ...] (--threshold).
    name (str): the designed controller's name; "" for designed_<rule>.
    out (str, os.PathLike or None): a folder to write the command's files into
        (controller.yaml, experiment.yaml, operating_points.csv, local_designs.csv,
        report.json); None writes nothing. experiment.yaml includes the experiment's file.
    force (bool): replace those files when they exist.

Returns:
    dict: "report" (report.json as a dict: request, plant names, every point with its local
    model, loops and check; NaN as None), "table" (the gain_table controller as YAML text,
    `<name>: {plugin: gain_table, settings: ...}`), "breakpoints" (NumPy array of the usable
    grid values) and "operating_points" (operating_points.csv's columns: NumPy arrays, and lists
    of str for status and problem).

Raises:
    ConfigError: a bad argument (named with what it expects), a name the experiment already has,
        an existing file without force=True, or no grid point giving a usable design (the
        report of what was computed is still written into `out`).
    PluginError: the optimizer plugin could not be loaded.
)doc")
      .def(
          "operating_points", &operating_points, py::arg("controller") = "",
          py::arg("schedule_on") = "", py::arg("grid") = "", py::arg("at") = py::list(),
          py::arg("out") = py::none(), py::arg("force") = false,
          R"doc(The operating points along a grid of one setpoint, as `gainsched analyze operating-points`.

The inputs, and the steady state, at which the controlled states rest at their setpoints, by
Newton's method with continuation along the grid (docs/gain-scheduling.md).

Args:
    controller (str): the controller whose loops give the pairing; "" for the experiment's only
        controller with loops: (--controller).
    schedule_on (str): the controlled variable swept (--schedule-on); required.
    grid (str or sequence of float): its values, "LO:HI:N", "v1,v2,..." or a sequence of numbers
        (--grid); required.
    at (dict or list of str): setpoints of the other controlled variables (--at).
    out (str, os.PathLike or None): a folder for operating_points.csv and, when a point is found
        and gnuplot is present, operating_points.gp and .png; None writes nothing.
    force (bool): replace those files when they exist.

Returns:
    dict: operating_points.csv's columns in its order: "<state>_sp" per controlled state, every
    input, every state, "residual", "iterations" and "rcond" as NumPy arrays, "status" ("found",
    "outside bounds", "singular", "not converged") and "problem" (why not found; "" when found)
    as lists of str. A point not found is in the columns with its status, not an error.

Raises:
    ConfigError: a missing or bad argument (named, with the choices), or an existing file
        without force=True.

Warns:
    UserWarning: per point not found, as the command's warnings ("Cb = 0.9: no operating point
        ..."), and when the figure could not be drawn (no gnuplot).
)doc")
      .def("optimal_bound", &optimal_bound_of, py::arg("scenario") = "",
           py::arg("out") = py::none(), py::arg("force") = false,
           R"doc(The optimal bound of a scenario, as `gainsched analyze optimal`.

Open-loop optimal control of each sub-episode with the setpoints and disturbances known and noise
off, by multiple shooting (Ipopt), replayed through the closed loop with the experiment's own
integrator: the lowest total cost any controller could reach on the scenario (docs/mpc.md).

Args:
    scenario (str): the scenario; "" for the simulate: section's (--scenario).
    out (str, os.PathLike or None): a folder for inputs.csv, trajectory.csv and summary.json;
        None writes nothing.
    force (bool): replace those files when they exist.

Returns:
    dict: summary.json's keys ("total_cost", "reward", "sub_episode_costs", "solves" with each
    sub-episode's Ipopt status and measures, "steps", "dt", "wall_seconds", ...), with "inputs"
    (inputs.csv's columns: "sub_episode", "step" and every input, NumPy arrays) and "trajectory"
    (the replay's columns, simulate's, NumPy arrays).

Raises:
    ConfigError: an unknown scenario, a loop with input dead time, a plant without derivatives
        or inputs, a problem above limits::optimal_bound_variables, or an existing file without
        force=True.
    Error: a sub-episode's problem was not solved (the message names it and Ipopt's status).
)doc");
}

}  // namespace gs::python
