// Experiments from Python: loading, and the simulate / evaluate / train commands as functions
// that return NumPy arrays and plain dicts, and write files only when given a folder.
#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <nlohmann/json.hpp>

#include "bindings.hpp"
#include "controllers.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/controller_statistics.hpp"
#include "gainsched/engine/loop/parameter_sampling.hpp"
#include "gainsched/engine/loop/rollouts.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/engine/training/fingerprint.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"
#include "gainsched/version.hpp"
#include "interruption.hpp"

namespace gs::python {

namespace {

namespace fs = std::filesystem;

/// The columns of a trajectory, each as a NumPy array.
py::dict trajectory_columns(const Trajectory& trajectory) {
  py::dict columns;
  const std::size_t rows = trajectory.rows();
  for (std::size_t c = 0; c < trajectory.columns().size(); ++c) {
    py::array_t<double> column(static_cast<py::ssize_t>(rows));
    double* data = column.mutable_data();
    for (std::size_t r = 0; r < rows; ++r)
      data[r] = trajectory.at(r, c);
    columns[py::str(trajectory.columns()[c])] = column;
  }
  return columns;
}

/// Refuses `out` (ConfigError naming it) unless it is a folder or a new name, and its files
/// unless each is a regular file or a new name, before any work: check_write_target, the guard
/// of every writer.
void check_results_folder(const py::object& out) {
  if (out.is_none())
    return;
  const fs::path folder = out.cast<fs::path>();
  check_write_target(folder, WriteTarget::folder);
  for (const char* name : {"trajectory.csv", "summary.json"})
    check_write_target(folder / name, WriteTarget::file);
}

/// Writes `files` into `out`, refusing to replace any unless `force`.
void write_results(const fs::path& out, bool force, const Trajectory& trajectory,
                   const nlohmann::json& summary) {
  create_folder(out);
  for (const char* name : {"trajectory.csv", "summary.json"}) {
    if (!force && fs::symlink_status(out / name).type() != fs::file_type::not_found) {
      throw ConfigError(
          fmt::format("{} exists: pass force=True to replace it", (out / name).string()));
    }
  }
  trajectory.write_csv(path_inside(out, "trajectory.csv"));
  write_file_atomically(path_inside(out, "summary.json"), summary.dump(2) + "\n");
}

// The experiment's estimator of controller `name` (none for a Python policy, or a controller
// without `estimator:`), as simulate and evaluate give it.
void give_estimator(ClosedLoop& loop, const Experiment& experiment, const std::string& name) {
  for (const ControllerSpec& spec : experiment.controllers()) {
    if (spec.name == name) {
      loop.set_estimator(experiment.create_estimator(name), experiment.estimator_measurements());
      return;
    }
  }
}

py::object to_python(const nlohmann::json& json) {
  return py::module_::import("json").attr("loads")(json.dump());
}

/// simulate's and evaluate's result: summary.json's document (written into `out` when given) and
/// the trajectory's columns. "drawn_parameters" is None for a scenario that draws no plant (the
/// file, as the CLI's, then has no such key), so that every result has it.
py::dict results(const py::object& out, bool force, const Trajectory& trajectory,
                 nlohmann::json summary) {
  if (!out.is_none())
    write_results(out.cast<fs::path>(), force, trajectory, summary);
  if (!summary.contains("drawn_parameters"))
    summary["drawn_parameters"] = nullptr;
  py::dict dict = to_python(summary);
  dict["trajectory"] = trajectory_columns(trajectory);
  return dict;
}

/// What the CLI's summary says of the controller's run (nmpc: the model it planned with, its
/// solves), over every rollout.
void add_controller_statistics(nlohmann::json& summary, ClosedLoop& loop) {
  if (const nlohmann::json statistics = loop.controller().statistics(); !statistics.empty())
    summary["controller_statistics"] = summarize_statistics(statistics);
}

/// A distribution as the experiment file writes it, with the interval it is truncated to
/// (`relative:` is read into the normal it stands for).
py::dict distribution_of(const ParameterDistribution& d) {
  py::dict dict;
  switch (d.kind) {
    case ParameterDistributionKind::normal:
      dict["distribution"] = "normal";
      dict["mean"] = d.mean;
      dict["std"] = d.std_dev;
      break;
    case ParameterDistributionKind::uniform:
      dict["distribution"] = "uniform";
      break;
    case ParameterDistributionKind::lognormal:
      dict["distribution"] = "lognormal";
      dict["mu"] = d.mean;
      dict["sigma"] = d.std_dev;
      break;
  }
  dict["low"] = d.low;
  dict["high"] = d.high;
  return dict;
}

/// What a scenario does to the plant: per sub-episode, the parameters it sets to another value
/// than plant.parameters; per drawn parameter, its distribution.
py::dict scenario_parameters(const Experiment& experiment, const std::string& name) {
  const Scenario& scenario = experiment.scenario(name);
  const std::vector<double>& nominal = experiment.loop().parameters;
  const auto& declared = experiment.plant().parameters();
  py::list values;
  for (const SubEpisode& sub : scenario.sub_episodes) {
    py::dict own;
    for (std::size_t i = 0; i < sub.parameters.size() && i < nominal.size(); ++i) {
      if (sub.parameters[i] != nominal[i] ||
          std::signbit(sub.parameters[i]) != std::signbit(nominal[i]))
        own[py::str(declared[i].name)] = sub.parameters[i];
    }
    values.append(own);
  }
  py::dict distributions;
  for (const ParameterDistribution& d : scenario.sampled_parameters)
    distributions[py::str(d.name)] = distribution_of(d);
  std::vector<std::string> varied;
  for (const std::size_t i : varied_parameters(scenario, nominal))
    varied.push_back(declared[i].name);
  py::dict dict;
  dict["values"] = values;
  dict["distributions"] = distributions;
  dict["varied"] = varied;
  return dict;
}

py::dict curve_point(const LearningCurvePoint& p) {
  py::dict point;
  point["batch"] = p.batch;
  point["evaluations"] = p.evaluations;
  point["best"] = p.best;
  point["batch_best"] = p.batch_best;
  point["batch_median"] = p.batch_median;
  point["seconds"] = p.seconds;
  return point;
}

py::dict simulate(const SharedExperiment& experiment, const py::object& controller,
                  const std::string& scenario_name, std::optional<std::uint64_t> seed,
                  std::optional<bool> noise_option, const std::string& policy,
                  const py::object& out, bool force, const std::string& action,
                  const std::string& like) {
  const auto& defaults = experiment->simulate_defaults();
  const std::string scenario_label = scenario_name.empty() ? defaults.scenario : scenario_name;
  const Scenario& scenario = experiment->scenario(scenario_label);
  const bool noise = noise_option.value_or(defaults.noise) && experiment->has_noise();
  const std::uint64_t episode_seed = seed.value_or(defaults.seed);
  check_results_folder(out);
  LoopController chosen =
      make_controller(*experiment, controller, defaults.controller, policy, action, like);
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  std::move(chosen.controller));
  give_estimator(loop, *experiment, chosen.name);
  Trajectory trajectory(loop.trajectory_columns(scenario));
  trajectory.reserve_rows(scenario.total_steps());
  Interruption& interruption = *chosen.interruption;
  loop.set_interruption_check([&interruption] { interruption.poll(); });
  const EpisodeResult result = interruption.release_gil_and(
      [&] { return loop.run(scenario, episode_seed, noise, &trajectory); });
  nlohmann::json summary{{"gainsched_version", kVersion},
                         {"experiment", experiment->name()},
                         {"controller", chosen.name},
                         {"scenario", scenario_label},
                         {"noise", noise},
                         {"seed", episode_seed},
                         {"steps", scenario.total_steps()},
                         {"dt", experiment->loop().dt},
                         {"total_cost", result.total_cost},
                         {"reward", -result.total_cost},
                         {"sub_episode_costs", result.sub_episode_costs}};
  if (!scenario.constraints.empty())
    summary["constraints"] = violations_to_json(scenario.constraints, {result.violations});
  if (!scenario.sampled_parameters.empty())
    summary["drawn_parameters"] = drawn_parameters_to_json(scenario, {result.drawn_parameters});
  add_controller_statistics(summary, loop);
  return results(out, force, trajectory, std::move(summary));
}

py::dict evaluate(const SharedExperiment& experiment, const py::object& controller,
                  const std::string& scenario_name, const std::string& policy,
                  std::optional<std::size_t> reps_option, std::optional<std::uint64_t> seed_option,
                  std::optional<bool> noise_option, bool allow_foreign_policy,
                  const py::object& out, bool force, const std::string& action,
                  const std::string& like) {
  const std::string scenario_label =
      scenario_name.empty() ? experiment->simulate_defaults().scenario : scenario_name;
  const Scenario& scenario = experiment->scenario(scenario_label);
  // The rollouts of `gainsched evaluate` and `run`: the run: section's seed, reps and noise.
  StudyPlan rollouts;
  if (auto run = experiment->document().find("run"))
    rollouts = parse_study_plan(*run, *experiment);
  const bool noise = noise_option.value_or(rollouts.noise) && experiment->has_noise();
  const std::uint64_t seed = seed_option.value_or(rollouts.seed);
  const std::size_t reps = reps_option.value_or(rollouts.reps);
  // The check of `evaluate --reps` (and run.reps), before any work or allocation.
  check_reps(reps, fmt::format("reps={}", reps));
  check_results_folder(out);
  LoopController chosen =
      make_controller(*experiment, controller, "", policy, action, like, allow_foreign_policy);
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  std::move(chosen.controller));
  give_estimator(loop, *experiment, chosen.name);
  Trajectory trajectory(loop.trajectory_columns(scenario));
  Interruption& interruption = *chosen.interruption;
  loop.set_interruption_check([&interruption] { interruption.poll(); });
  const Rollouts rollouts_run = interruption.release_gil_and(
      [&] { return run_rollouts(loop, scenario, seed, reps, noise, &trajectory); });
  nlohmann::json summary{{"gainsched_version", kVersion},
                         {"experiment", experiment->name()},
                         {"controller", chosen.name},
                         {"policy", policy},
                         {"scenario", scenario_label},
                         {"noise", noise},
                         {"seed", seed},
                         {"reps", reps},
                         {"rewards", rollouts_run.rewards},
                         {"reward_mean", rollouts_run.mean},
                         {"reward_std", rollouts_run.stddev},
                         {"reward_min", rollouts_run.min},
                         {"reward_max", rollouts_run.max}};
  if (!scenario.constraints.empty())
    summary["constraints"] = violations_to_json(scenario.constraints, rollouts_run.violations);
  if (!scenario.sampled_parameters.empty())
    summary["drawn_parameters"] = drawn_parameters_to_json(scenario, rollouts_run.drawn_parameters);
  add_controller_statistics(summary, loop);
  return results(out, force, trajectory, std::move(summary));
}

py::dict train(const SharedExperiment& experiment, const std::string& controller,
               const std::string& budget, std::size_t threads, const py::object& callback,
               const py::object& checkpoint, bool resume) {
  const TrainingSpec spec = experiment->training(controller, budget);
  check_threads(threads);
  TrainingRunOptions run;
  run.threads = threads;
  if (!checkpoint.is_none()) {
    run.checkpoint_file = checkpoint.cast<fs::path>();
    // Before reading it to resume, and before any batch: the guard of every writer.
    check_write_target(run.checkpoint_file, WriteTarget::file);
    if (resume && fs::exists(run.checkpoint_file)) {
      TrainingCheckpoint saved = read_checkpoint(run.checkpoint_file);
      check_checkpoint_matches(saved, experiment->name(), controller, spec);
      require_checkpoint_fingerprint(saved, experiment_fingerprint(*experiment, controller));
      run.resume_from = std::move(saved);
    }
  }
  std::vector<std::string> warnings;
  run.warning = [&warnings](const std::string& text) { warnings.push_back(text); };
  // After every batch (its checkpoint, when due, already written): Ctrl-C and the callback.
  // An exception from either ends train() there, leaving the last checkpoint in place.
  run.progress = [&callback](const LearningCurvePoint& point, std::size_t total) {
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0)
      throw py::error_already_set();
    if (!callback.is_none()) {
      py::dict progress = curve_point(point);
      progress["budget"] = total;
      callback(progress);
    }
  };
  TrainingOutcome outcome;
  {
    py::gil_scoped_release release;
    outcome = gs::train(*experiment, controller, spec, run);
  }
  auto policy = experiment->create_controller(controller);
  policy->set_parameters(outcome.best);
  py::dict result;
  result["controller"] = controller;
  result["best_cost"] = outcome.best_cost;
  result["parameters"] =
      py::array_t<double>(static_cast<py::ssize_t>(outcome.best.size()), outcome.best.data());
  result["policy"] = to_python(policy->save());
  py::list curve;
  for (const auto& point : outcome.curve)
    curve.append(curve_point(point));
  result["curve"] = curve;
  result["evaluations"] = outcome.evaluations;
  result["failures"] = outcome.failures;
  result["seconds"] = outcome.seconds;
  result["threads"] = outcome.threads;
  result["resumed_at_batch"] =
      outcome.resumed_at_batch ? py::cast(*outcome.resumed_at_batch) : py::object(py::none());
  result["warnings"] = warnings;
  return result;
}

// Pickling (issue 30): an experiment travels as where it came from, and is loaded again there.
// The origin rides in the shared_ptr's deleter, so no table outlives the experiment.
struct ExperimentOrigin {
  std::string file;         ///< the file loaded (absolute), or else
  std::string text;         ///< the YAML text parsed, with
  std::string source_name;  ///< the name standing for its file
  void operator()(Experiment* experiment) const { delete experiment; }
};

SharedExperiment remembering(std::unique_ptr<Experiment> experiment, ExperimentOrigin origin) {
  return SharedExperiment(experiment.release(), std::move(origin));
}

SharedExperiment load_file(const fs::path& file) {
  ExperimentOrigin origin{fs::absolute(file).string(), "", ""};
  return remembering(Experiment::load(file), std::move(origin));
}

SharedExperiment parse_text(const std::string& text, const std::string& source_name) {
  return remembering(Experiment::parse(text, source_name), ExperimentOrigin{"", text, source_name});
}

py::tuple experiment_state(const SharedExperiment& experiment) {
  const auto* origin = std::get_deleter<ExperimentOrigin>(experiment);
  if (origin == nullptr)
    throw py::type_error("this Experiment does not know the file or text it came from");
  return py::make_tuple(1, origin->file, origin->text, origin->source_name);
}

SharedExperiment experiment_from_state(const py::tuple& state) {
  if (state.size() != 4 || state[0].cast<int>() != 1)
    throw py::value_error("not the pickled state of a gainsched.Experiment (format 1)");
  const auto file = state[1].cast<std::string>();
  const auto text = state[2].cast<std::string>();
  const auto source_name = state[3].cast<std::string>();
  py::gil_scoped_release release;
  return file.empty() ? parse_text(text, source_name) : load_file(file);
}

SharedExperiment from_source(const py::object& source, const std::string& name) {
  const auto os = py::module_::import("os");
  const std::string here = os.attr("getcwd")().cast<std::string>();
  std::string text;
  std::string source_name;
  if (py::isinstance<py::dict>(source)) {
    // JSON is YAML; indented, so that messages' line numbers point somewhere useful.
    text = py::module_::import("json")
               .attr("dumps")(source, py::arg("indent") = 1)
               .cast<std::string>();
    source_name = (fs::path(here) / name).string();
  } else if (py::isinstance<py::str>(source) &&
             source.cast<std::string>().find('\n') != std::string::npos) {
    text = source.cast<std::string>();
    source_name = (fs::path(here) / "<string>").string();
  } else if (py::isinstance<py::str>(source) || py::isinstance(source, os.attr("PathLike"))) {
    const fs::path file = os.attr("fspath")(source).cast<std::string>();
    py::gil_scoped_release release;
    return load_file(file);
  } else {
    throw py::type_error(
        fmt::format("Experiment(source): expected a file name, YAML text or a dict, not {}",
                    py::type::of(source).attr("__name__").cast<std::string>()));
  }
  py::gil_scoped_release release;
  return parse_text(text, source_name);
}

}  // namespace

void bind_experiment(py::module_& m) {
  py::class_<Experiment, SharedExperiment> experiment(
      m, "Experiment", R"doc(A loaded and validated experiment file (docs/experiment-files.md).

The plant, loop, integrator, scenarios, controllers and simulate defaults of one experiment, and
the commands of the CLI as methods returning NumPy arrays and dicts: simulate, evaluate, train,
run, steady_states, rga, design, operating_points and optimal_bound. Environments (gainsched.Env)
and plants (Experiment.plant) made from it keep it alive.

Example:
    >>> experiment = gainsched.Experiment("examples/cstr_paper/static_pid.yaml")
    >>> experiment.simulate()["total_cost"]
)doc");
  experiment
      .def(py::init(&from_source), py::arg("source"), py::arg("name") = "<dict>",
           R"doc(Loads and validates an experiment, as `gainsched validate` does.

Args:
    source (str, os.PathLike or dict): a file name, YAML text (a str with a newline) or a dict
        of the same document.
    name (str): for a dict, the file name messages use (relative paths in the document start
        from the current directory, as they do for YAML text).

Raises:
    ConfigError: the document is invalid (the message starts file:line:col: key.path:).
    PluginError: a plugin it names could not be loaded.
    TypeError: `source` is none of the above.
)doc")
      .def_static(
          "load", [](const fs::path& file) { return load_file(file); }, py::arg("file"),
          py::call_guard<py::gil_scoped_release>(),
          R"doc(Loads and validates an experiment file, as `gainsched validate`.

Args:
    file (str or os.PathLike): the experiment file (YAML).

Returns:
    Experiment: the loaded experiment.

Raises:
    ConfigError: the file cannot be read or is invalid (file:line:col: key.path: ...).
    PluginError: a plugin it names could not be loaded.
)doc")
      .def_static(
          "parse",
          [](const std::string& text, const std::string& source) {
            return parse_text(text, source);
          },
          py::arg("text"), py::arg("source") = "<string>", py::call_guard<py::gil_scoped_release>(),
          R"doc(An experiment from YAML text.

Args:
    text (str): the document.
    source (str): the name messages give it; relative paths start from its folder.

Returns:
    Experiment: the loaded experiment.

Raises:
    ConfigError: the document is invalid (source:line:col: key.path: ...).
    PluginError: a plugin it names could not be loaded.
)doc")
      .def_property_readonly("name", &Experiment::name, "str: the experiment's name (name:).")
      .def_property_readonly("preset", &Experiment::preset,
                             "str: the preset it builds on (preset:), \"\" for none.")
      .def_property_readonly(
          "plant", [](const SharedExperiment& e) { return PythonPlant(e); },
          "Plant: the experiment's plant (it keeps the experiment alive).")
      .def_property_readonly(
          "dt", [](const Experiment& e) { return e.loop().dt; },
          "float: the control interval (loop.dt), in the plant's time unit.")
      .def_property_readonly(
          "controlled", [](const Experiment& e) { return e.loop().controlled_names; },
          "list of str: the controlled states (loop.controlled), in order.")
      .def_property_readonly(
          "scenarios",
          [](const Experiment& e) {
            std::vector<std::string> names;
            for (const auto& s : e.scenarios())
              names.push_back(s.name);
            return names;
          },
          "list of str: the scenarios' names, in the file's order.")
      .def(
          "scenario_steps",
          [](const Experiment& e, const std::string& name) {
            std::vector<std::size_t> steps;
            for (const auto& sub : e.scenario(name).sub_episodes)
              steps.push_back(sub.steps);
            return steps;
          },
          py::arg("scenario"), R"doc(The steps of each sub-episode of a scenario.

Args:
    scenario (str): the scenario's name.

Returns:
    list of int: one count per sub-episode.

Raises:
    ConfigError: no scenario has that name (the message lists them).
)doc")
      .def("scenario_parameters", &scenario_parameters, py::arg("scenario"),
           R"doc(The plant a scenario simulates, against the nominal model (docs/uncertainty.md).

Args:
    scenario (str): the scenario's name.

Returns:
    dict: "values", per sub-episode a dict {name: value} of the parameters it sets to another
    value than plant.parameters (empty: the nominal model's); "distributions", {name: dict} of
    each parameter drawn per rollout, with "distribution" ("normal", "uniform" or "lognormal"),
    "mean" and "std" (normal; relative: r is read into the normal of std r x |nominal|), "mu"
    and "sigma" (lognormal) and the interval "low", "high" it is truncated to (the declared
    range unless the file narrows it); "varied", the names of the param_<name> trajectory
    columns, in plant order.

Raises:
    ConfigError: no scenario has that name (the message lists them).
)doc")
      .def_property_readonly(
          "controllers",
          [](const Experiment& e) {
            py::dict controllers;
            for (const auto& c : e.controllers())
              controllers[py::str(c.name)] = c.plugin;
            return controllers;
          },
          "dict: each controller's name and its plugin, in the file's order.")
      .def_property_readonly(
          "simulate_defaults",
          [](const Experiment& e) {
            const auto& d = e.simulate_defaults();
            py::dict dict;
            dict["controller"] = d.controller;
            dict["scenario"] = d.scenario;
            dict["noise"] = d.noise;
            dict["seed"] = d.seed;
            return dict;
          },
          "dict: the simulate: section's controller, scenario, noise and seed "
          "(the defaults of simulate()).")
      .def_property_readonly("warnings", &Experiment::warnings,
                             "list of str: what validation warned about (`gainsched validate`'s "
                             "warnings).")
      .def("simulate", &simulate, py::arg("controller") = py::none(), py::arg("scenario") = "",
           py::arg("seed") = py::none(), py::arg("noise") = py::none(), py::arg("policy") = "",
           py::arg("out") = py::none(), py::arg("force") = false, py::arg("action") = "inputs",
           py::arg("like") = "",
           R"doc(One episode of a scenario, as `gainsched simulate`.

Args:
    controller (str, callable or None): one of the experiment's controllers, or a Python policy
        observation -> action (a NumPy array in, an array of numbers out; see `action`); None:
        the simulate: section's (--controller).
    scenario (str): the scenario; "": the simulate: section's (--scenario).
    seed (int or None): the noise seed; None: the simulate: section's (--seed).
    noise (bool or None): measurement noise on or off; None: the simulate: section's (--noise).
    policy (str): a policy.json to load into the controller (--policy).
    out (str, os.PathLike or None): a folder for trajectory.csv and summary.json; None writes
        nothing (--out).
    force (bool): replace those files when they exist.
    action (str): for a Python policy, what it returns: "inputs" (the plant's inputs) or
        "pid_gains" (PID gains in [-1, 1] through the PID layer of controller `like`).
    like (str): the controller whose observation and PID layer a Python policy gets.

Returns:
    dict: summary.json's keys (total_cost, reward, sub_episode_costs, seed, steps, dt, ...),
    "drawn_parameters" ({"names": [...], "rollouts": [[one value per name]]}: the plant this
    episode drew from its seed; None when the scenario draws none), "controller_statistics"
    when the controller keeps any (nmpc: "model", "nominal" or the parameters its settings
    override, and its solves) and "trajectory",
    simulate's columns as NumPy arrays (param_<name> for each parameter the scenario varies).

Raises:
    ConfigError: an unknown controller or scenario, a bad policy file, an existing file without
        force=True.
    IntegrationError: the integration failed (the message names scenario, sub-episode, step).
    PluginFailure: a plugin broke its contract.
    ConfigError: also an unknown action mode, or pid_gains without a `like` with loops:.
    ValueError: a Python policy returned the wrong number of values.
)doc")
      .def("evaluate", &evaluate, py::arg("controller"), py::arg("scenario") = "",
           py::arg("policy") = "", py::arg("reps") = py::none(), py::arg("seed") = py::none(),
           py::arg("noise") = py::none(), py::arg("allow_foreign_policy") = false,
           py::arg("out") = py::none(), py::arg("force") = false, py::arg("action") = "inputs",
           py::arg("like") = "",
           R"doc(Noisy test rollouts of one controller, as `gainsched evaluate`.

Rollout r uses the seed derive_seed(seed, [r]): every controller sees the same noise.

Args:
    controller (str or callable): one of the experiment's controllers, or a Python policy (see
        simulate).
    scenario (str): the scenario; "": the simulate: section's (--scenario).
    policy (str): a policy.json to load into the controller (--policy).
    reps (int or None): rollouts; None: the run: section's (--reps).
    seed (int or None): the seed of the rollouts' noise; None: the run: section's (--seed).
    noise (bool or None): noise on or off; None: the run: section's (--noise).
    allow_foreign_policy (bool): load a policy trained on another experiment.
    out (str, os.PathLike or None): a folder for trajectory.csv (the first rollout) and
        summary.json; None writes nothing.
    force (bool): replace those files when they exist.
    action (str): for a Python policy, "inputs" or "pid_gains" (see simulate).
    like (str): the controller whose observation and PID layer a Python policy gets.

Returns:
    dict: summary.json's keys (rewards, reward_mean, reward_std, reward_min, reward_max, seed,
    reps, ...), "drawn_parameters" ({"names": [...], "rollouts": one row of values per
    rollout}: the plant rollout r drew, the same for every controller; None when the scenario
    draws none), "controller_statistics" over every rollout when the controller keeps any
    (see simulate) and "trajectory", the first rollout's columns as NumPy arrays.

Raises:
    ConfigError: an unknown controller or scenario, reps of 0 or above limits::reps, a policy of
        another experiment without allow_foreign_policy, an existing file without force=True.
    IntegrationError: the integration failed.
    PluginFailure: a plugin broke its contract.
    ConfigError: also an unknown action mode, or pid_gains without a `like` with loops:.
    ValueError: a Python policy returned the wrong number of values.
)doc")
      .def("train", &train, py::arg("controller"), py::arg("budget") = "", py::arg("threads") = 0,
           py::arg("callback") = py::none(), py::arg("checkpoint") = py::none(),
           py::arg("resume") = false,
           R"doc(Trains a controller by its training: section, as `gainsched train`.

Args:
    controller (str): the controller to train.
    budget (str): one of its training.budgets (--budget); "" for the full training.
    threads (int): evaluation threads; 0: every core (--threads). The result does not depend
        on it.
    callback (callable or None): called after every batch with a dict (batch, evaluations,
        best, batch_best, batch_median, seconds, budget); an exception it raises ends training
        there.
    checkpoint (str, os.PathLike or None): a checkpoint file written every checkpoint_every
        batches (--checkpoint).
    resume (bool): continue from `checkpoint` when it exists, bit for bit (--resume).

Returns:
    dict: controller, best_cost, parameters (NumPy array), policy (policy.json's document),
    curve (one dict per batch), evaluations, failures, seconds, threads, resumed_at_batch
    (None when not resumed) and warnings (list of str).

Raises:
    ConfigError: no training: section, an unknown budget, threads above the limit, a checkpoint
        of another experiment, controller or training.
    PluginError: the optimizer plugin could not be loaded or misbehaved.
    KeyboardInterrupt: Ctrl-C, after the batch in progress (the last checkpoint stays).
)doc");
  add_study_methods(experiment);
  add_design_methods(experiment);
  // pickle and copy.deepcopy: the file again (absolute path), or the text and its source name.
  experiment.def(py::pickle(&experiment_state, &experiment_from_state));
}

}  // namespace gs::python
