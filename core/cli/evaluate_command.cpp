#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "command_options.hpp"
#include "commands.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/controller_statistics.hpp"
#include "gainsched/engine/loop/rollouts.hpp"
#include "gainsched/engine/study/policy_file.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/version.hpp"
#include "output.hpp"
#include "rollout_plots.hpp"
#include "setpoint_check.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

namespace {

struct EvaluateOptions {
  std::string experiment;
  std::string controller;
  std::string policy;                 // empty: the controller as configured
  bool allow_foreign_policy = false;  // a policy trained for something else: warn, not refuse
  std::string scenario;               // empty: the experiment's simulate.scenario
  // Unset: those of `run`'s evaluation rollouts (run.reps, run.noise, run.seed; 10, on, 0).
  std::optional<std::size_t> reps;
  std::string noise;  // "", "on" or "off"
  std::optional<std::uint64_t> seed;
  std::string out;
  bool force = false;
  bool plot = false;  // also draw plots/ of the first rollout (the figures of `run`)
  bool no_setpoint_check = false;
};

int evaluate(const EvaluateOptions& options) {
  const auto experiment = Experiment::load(options.experiment);
  const std::string scenario_name =
      options.scenario.empty() ? experiment->simulate_defaults().scenario : options.scenario;
  const Scenario& scenario = experiment->scenario(scenario_name);
  warn_unreachable_setpoints(*experiment, {&scenario}, options.controller,
                             options.no_setpoint_check);
  // The rollouts of `gainsched run` (seed, reps, noise of `run:`, or their defaults): the same
  // policy gets the same numbers from both commands.
  StudyPlan rollouts;
  if (auto run = experiment->document().find("run"))
    rollouts = parse_study_plan(*run, *experiment);
  const bool noise =
      (options.noise.empty() ? rollouts.noise : options.noise == "on") && experiment->has_noise();
  const std::uint64_t seed = options.seed.value_or(rollouts.seed);
  const std::size_t reps = options.reps.value_or(rollouts.reps);
  check_reps(reps, fmt::format("--reps {}", reps));

  auto controller = experiment->create_controller(options.controller);
  if (!options.policy.empty()) {
    PolicyLoadOptions load;
    load.allow_foreign = options.allow_foreign_policy;
    load.warn = [](const std::string& text) { std::fprintf(stderr, "note: %s\n", text.c_str()); };
    load_policy(*experiment, options.controller, controller, read_policy_file(options.policy),
                options.policy, load);
  }
  const fs::path out =
      options.out.empty()
          ? default_output_folder(experiment->name(),
                                  fmt::format("evaluate-{}-{}", options.controller, scenario_name))
          : fs::path(options.out);
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  std::move(controller));
  loop.set_estimator(experiment->create_estimator(options.controller),
                     experiment->estimator_measurements());
  const OutputClaim claim =
      options.plot ? prepare_output(out, {"trajectory.csv", "summary.json", "plots"}, options.force)
                   : prepare_output(out, {"trajectory.csv", "summary.json"}, options.force);

  Trajectory trajectory(loop.trajectory_columns(scenario));
  const Rollouts rollouts_run = run_rollouts(loop, scenario, seed, reps, noise, &trajectory);
  const std::vector<double>& rewards = rollouts_run.rewards;
  const double mean = rollouts_run.mean;
  const double stddev = rollouts_run.stddev;

  trajectory.write_csv(path_inside(out, "trajectory.csv"));
  nlohmann::json summary{
      {"gainsched_version", kVersion},
      {"experiment", experiment->name()},
      {"controller", options.controller},
      {"policy", options.policy},
      {"scenario", scenario_name},
      {"noise", noise},
      {"seed", seed},
      {"steps", scenario.total_steps()},
      {"time_unit", std::string(experiment->plant().time_unit())},
      {"dt", experiment->loop().dt},
      {"duration", static_cast<double>(scenario.total_steps()) * experiment->loop().dt},
      {"reps", reps},
      {"rewards", rewards},
      {"reward_mean", mean},
      {"reward_std", stddev},
      {"reward_min", rollouts_run.min},
      {"reward_max", rollouts_run.max},
      {"scenarios", {{scenario_name, {{"total_cost", -mean}, {"reward", mean}}}}}};
  if (!scenario.constraints.empty()) {
    summary["constraints"] = violations_to_json(scenario.constraints, rollouts_run.violations);
    summary["scenarios"][scenario_name]["constraints"] = summary["constraints"];
  }
  // Every rollout's steps: reset() between rollouts leaves a controller's statistics alone.
  if (const nlohmann::json statistics = loop.controller().statistics(); !statistics.empty())
    summary["controller_statistics"] = summarize_statistics(statistics);
  if (const Estimator* estimator = loop.estimator()) {
    summary["estimation"] =
        estimator_summary(loop.estimator_plugin().plugin_name(), estimator->variable_names(),
                          rollouts_run.estimation, estimator->statistics());
  }
  write_file_atomically(path_inside(out, "summary.json"), summary.dump(2) + "\n");
  std::printf("%s\n", fmt::format("{} on {} ({} rep(s), noise {}): reward {:.6g} +- {:.2g} (min "
                                  "{:.6g}, max {:.6g})",
                                  options.controller, scenario_name, reps, noise ? "on" : "off",
                                  mean, stddev, rollouts_run.min, rollouts_run.max)
                          .c_str());
  if (summary.contains("constraints"))
    print_violations(summary["constraints"]);
  std::printf("results in %s\n", out.string().c_str());
  return options.plot ? draw_rollout_plots("evaluate", *experiment, options.controller,
                                           scenario_name, trajectory, out)
                      : 0;
}

}  // namespace

void register_evaluate(CommandRegistry& commands) {
  const auto options = std::make_shared<EvaluateOptions>();
  CLI::App& command = commands.add(
      "evaluate", "Reward of a controller (or a trained policy) over repeated noisy rollouts",
      [options] { return evaluate(*options); });
  command.add_option("experiment", options->experiment, "Experiment file (YAML)")->required();
  command.add_option("--controller", options->controller, "Controller to evaluate")->required();
  command.add_option("--policy", options->policy, "Parameters to load (policy.json)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            return text.empty() ? std::string("an empty file name: give a policy.json") : "";
          },
          "FILE"));
  command.add_flag("--allow-foreign-policy", options->allow_foreign_policy,
                   "Use a policy trained for another controller or experiment (with a "
                   "warning) instead of refusing it");
  command.add_option("--scenario", options->scenario, "Scenario to run");
  command
      .add_option("--reps", options->reps,
                  fmt::format("Rollouts (default: run.reps, else 10; at most {})", limits::reps))
      ->check(whole_number(1, limits::reps, "a number of rollouts (limits::reps)"));
  command.add_option("--noise", options->noise, "Measurement noise")
      ->check(CLI::IsMember({"on", "off"}));
  command.add_option("--seed", options->seed, "Seed of the rollouts (default: run.seed, else 0)")
      ->check(whole_number(0, kAnySeed, "a seed"));
  command.add_option("--out", options->out, "Output folder")->check(folder());
  command.add_flag("--force", options->force, "Overwrite existing results");
  command.add_flag("--plot", options->plot,
                   "Also draw plots/ of the first rollout with gnuplot, as run does");
  add_setpoint_check_flag(command, options->no_setpoint_check);
}

}  // namespace gs::cli
