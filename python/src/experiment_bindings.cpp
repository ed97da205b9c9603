// Experiments from Python: loading, and the simulate / evaluate / train commands as functions
// that return NumPy arrays and plain dicts, and write files only when given a folder.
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

py::object to_python(const nlohmann::json& json) {
  return py::module_::import("json").attr("loads")(json.dump());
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
  const bool noise = noise_option.value_or(defaults.noise) && experiment->loop().noise.active();
  const std::uint64_t episode_seed = seed.value_or(defaults.seed);
  check_results_folder(out);
  LoopController chosen =
      make_controller(*experiment, controller, defaults.controller, policy, action, like);
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  std::move(chosen.controller));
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
  if (!out.is_none())
    write_results(out.cast<fs::path>(), force, trajectory, summary);
  py::dict dict = to_python(summary);
  dict["trajectory"] = trajectory_columns(trajectory);
  return dict;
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
  const bool noise = noise_option.value_or(rollouts.noise) && experiment->loop().noise.active();
  const std::uint64_t seed = seed_option.value_or(rollouts.seed);
  const std::size_t reps = reps_option.value_or(rollouts.reps);
  // The check of `evaluate --reps` (and run.reps), before any work or allocation.
  check_reps(reps, fmt::format("reps={}", reps));
  check_results_folder(out);
  LoopController chosen =
      make_controller(*experiment, controller, "", policy, action, like, allow_foreign_policy);
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  std::move(chosen.controller));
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
  if (!out.is_none())
    write_results(out.cast<fs::path>(), force, trajectory, summary);
  py::dict dict = to_python(summary);
  dict["trajectory"] = trajectory_columns(trajectory);
  return dict;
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
    return SharedExperiment(Experiment::load(file));
  } else {
    throw py::type_error(
        fmt::format("Experiment(source): expected a file name, YAML text or a dict, not {}",
                    py::type::of(source).attr("__name__").cast<std::string>()));
  }
  py::gil_scoped_release release;
  return SharedExperiment(Experiment::parse(text, source_name));
}

}  // namespace

void bind_experiment(py::module_& m) {
  py::class_<Experiment, SharedExperiment> experiment(m, "Experiment");
  experiment
      .def(py::init(&from_source), py::arg("source"), py::arg("name") = "<dict>",
           "Loads and validates an experiment, as `gainsched validate` does, from a file name "
           "(str or os.PathLike), YAML text (a str with a newline) or a dict of the same "
           "document (`name` then stands for the file in messages; relative paths start from "
           "the current directory).")
      .def_static(
          "load", [](const fs::path& file) { return SharedExperiment(Experiment::load(file)); },
          py::arg("file"), py::call_guard<py::gil_scoped_release>(),
          "Loads and validates an experiment file (as `gainsched validate`).")
      .def_static(
          "parse",
          [](const std::string& text, const std::string& source) {
            return SharedExperiment(Experiment::parse(text, source));
          },
          py::arg("text"), py::arg("source") = "<string>", py::call_guard<py::gil_scoped_release>(),
          "An experiment from YAML text; `source` names it in messages and is the folder "
          "relative paths start from.")
      .def_property_readonly("name", &Experiment::name)
      .def_property_readonly("preset", &Experiment::preset)
      .def_property_readonly("plant", [](const SharedExperiment& e) { return PythonPlant(e); })
      .def_property_readonly("dt", [](const Experiment& e) { return e.loop().dt; })
      .def_property_readonly("controlled",
                             [](const Experiment& e) { return e.loop().controlled_names; })
      .def_property_readonly("scenarios",
                             [](const Experiment& e) {
                               std::vector<std::string> names;
                               for (const auto& s : e.scenarios())
                                 names.push_back(s.name);
                               return names;
                             })
      .def(
          "scenario_steps",
          [](const Experiment& e, const std::string& name) {
            std::vector<std::size_t> steps;
            for (const auto& sub : e.scenario(name).sub_episodes)
              steps.push_back(sub.steps);
            return steps;
          },
          py::arg("scenario"), "The steps of each sub-episode of a scenario.")
      .def_property_readonly("controllers",
                             [](const Experiment& e) {
                               py::dict controllers;
                               for (const auto& c : e.controllers())
                                 controllers[py::str(c.name)] = c.plugin;
                               return controllers;
                             })
      .def_property_readonly("simulate_defaults",
                             [](const Experiment& e) {
                               const auto& d = e.simulate_defaults();
                               py::dict dict;
                               dict["controller"] = d.controller;
                               dict["scenario"] = d.scenario;
                               dict["noise"] = d.noise;
                               dict["seed"] = d.seed;
                               return dict;
                             })
      .def_property_readonly("warnings", &Experiment::warnings)
      .def("simulate", &simulate, py::arg("controller") = py::none(), py::arg("scenario") = "",
           py::arg("seed") = py::none(), py::arg("noise") = py::none(), py::arg("policy") = "",
           py::arg("out") = py::none(), py::arg("force") = false, py::arg("action") = "inputs",
           py::arg("like") = "")
      .def("evaluate", &evaluate, py::arg("controller"), py::arg("scenario") = "",
           py::arg("policy") = "", py::arg("reps") = py::none(), py::arg("seed") = py::none(),
           py::arg("noise") = py::none(), py::arg("allow_foreign_policy") = false,
           py::arg("out") = py::none(), py::arg("force") = false, py::arg("action") = "inputs",
           py::arg("like") = "")
      .def("train", &train, py::arg("controller"), py::arg("budget") = "", py::arg("threads") = 0,
           py::arg("callback") = py::none(), py::arg("checkpoint") = py::none(),
           py::arg("resume") = false);
  add_study_methods(experiment);
}

}  // namespace gs::python
