#include <cstdio>
#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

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
#include "gainsched/version.hpp"
#include "output.hpp"
#include "rollout_plots.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

int evaluate(const EvaluateOptions& options) {
  const auto experiment = Experiment::load(options.experiment);
  const std::string scenario_name =
      options.scenario.empty() ? experiment->simulate_defaults().scenario : options.scenario;
  const Scenario& scenario = experiment->scenario(scenario_name);
  // The rollouts of `gainsched run` (seed, reps, noise of `run:`, or their defaults): the same
  // policy gets the same numbers from both commands.
  StudyPlan rollouts;
  if (auto run = experiment->document().find("run"))
    rollouts = parse_study_plan(*run, *experiment);
  const bool noise = (options.noise.empty() ? rollouts.noise : options.noise == "on") &&
                     experiment->loop().noise.active();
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
  const OutputClaim claim =
      options.plot ? prepare_output(out, {"trajectory.csv", "summary.json", "plots"}, options.force)
                   : prepare_output(out, {"trajectory.csv", "summary.json"}, options.force);

  Trajectory trajectory(loop.trajectory_columns());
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
  // Every rollout's steps: reset() between rollouts leaves a controller's statistics alone.
  if (const nlohmann::json statistics = loop.controller().statistics(); !statistics.empty())
    summary["controller_statistics"] = summarize_statistics(statistics);
  write_file_atomically(path_inside(out, "summary.json"), summary.dump(2) + "\n");
  std::printf("%s\n", fmt::format("{} on {} ({} rep(s), noise {}): reward {:.6g} +- {:.2g} (min "
                                  "{:.6g}, max {:.6g})",
                                  options.controller, scenario_name, reps, noise ? "on" : "off",
                                  mean, stddev, rollouts_run.min, rollouts_run.max)
                          .c_str());
  std::printf("results in %s\n", out.string().c_str());
  return options.plot ? draw_rollout_plots("evaluate", *experiment, options.controller,
                                           scenario_name, trajectory, out)
                      : 0;
}

}  // namespace gs::cli
