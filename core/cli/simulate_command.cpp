#include "commands.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "command_options.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/controller_statistics.hpp"
#include "gainsched/error.hpp"
#include "gainsched/version.hpp"
#include "output.hpp"
#include "rollout_plots.hpp"
#include "setpoint_check.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

namespace {

struct SimulateOptions {
  std::string experiment;
  std::string controller;  // empty: the experiment's simulate.controller
  std::string scenario;    // empty: the experiment's simulate.scenario
  std::string noise;       // "", "on" or "off"
  std::optional<std::uint64_t> seed;
  std::string out;  // empty: results/<experiment>/simulate-<controller>-<scenario>
  bool force = false;
  bool plot = false;  // also draw plots/ (the figures of `run`)
  bool no_setpoint_check = false;
};

int simulate(const SimulateOptions& options) {
  const auto experiment = Experiment::load(options.experiment);
  const auto& defaults = experiment->simulate_defaults();
  const std::string controller_name =
      options.controller.empty() ? defaults.controller : options.controller;
  const std::string scenario_name = options.scenario.empty() ? defaults.scenario : options.scenario;
  // Noise is on only if asked for and the loop has any: the summary reports what happened.
  const bool noise =
      (options.noise.empty() ? defaults.noise : options.noise == "on") && experiment->has_noise();
  const std::uint64_t seed = options.seed.value_or(defaults.seed);
  const Scenario& scenario = experiment->scenario(scenario_name);
  warn_unreachable_setpoints(*experiment, {&scenario}, controller_name, options.no_setpoint_check);
  const fs::path out =
      options.out.empty()
          ? default_output_folder(experiment->name(),
                                  fmt::format("simulate-{}-{}", controller_name, scenario_name))
          : fs::path(options.out);
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  experiment->create_controller(controller_name));
  loop.set_estimator(experiment->create_estimator(controller_name),
                     experiment->estimator_measurements());
  const OutputClaim claim =
      options.plot ? prepare_output(out, {"trajectory.csv", "summary.json", "plots"}, options.force)
                   : prepare_output(out, {"trajectory.csv", "summary.json"}, options.force);
  Trajectory trajectory(loop.trajectory_columns(scenario));
  trajectory.reserve_rows(scenario.total_steps());
  const auto started = std::chrono::steady_clock::now();
  const EpisodeResult result = loop.run(scenario, seed, noise, &trajectory);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  trajectory.write_csv(path_inside(out, "trajectory.csv"));
  nlohmann::json summary{
      {"gainsched_version", kVersion},
      {"experiment", experiment->name()},
      {"experiment_file", fs::absolute(options.experiment).string()},
      {"controller", controller_name},
      {"scenario", scenario_name},
      {"noise", noise},
      {"seed", seed},
      {"integrator", std::string(method_name(experiment->integrator().method))},
      {"steps", scenario.total_steps()},
      {"time_unit", std::string(experiment->plant().time_unit())},
      {"dt", experiment->loop().dt},
      {"duration", static_cast<double>(scenario.total_steps()) * experiment->loop().dt},
      {"total_cost", result.total_cost},
      {"reward", -result.total_cost},
      {"sub_episode_costs", result.sub_episode_costs},
      {"wall_seconds", seconds},
      {"scenarios",
       {{scenario_name, {{"total_cost", result.total_cost}, {"reward", -result.total_cost}}}}}};
  if (!scenario.constraints.empty()) {
    summary["constraints"] = violations_to_json(scenario.constraints, {result.violations});
    summary["scenarios"][scenario_name]["constraints"] = summary["constraints"];
  }
  if (const nlohmann::json statistics = loop.controller().statistics(); !statistics.empty())
    summary["controller_statistics"] = summarize_statistics(statistics);
  if (const Estimator* estimator = loop.estimator()) {
    summary["estimation"] =
        estimator_summary(loop.estimator_plugin().plugin_name(), estimator->variable_names(),
                          result.estimation, estimator->statistics());
  }
  write_file_atomically(path_inside(out, "summary.json"), summary.dump(2) + "\n");

  std::printf("%s\n",
              fmt::format("{} on {} ({} steps, noise {}): total cost {:.10g}, reward {:.10g}",
                          controller_name, scenario_name, scenario.total_steps(),
                          noise ? fmt::format("on, seed {}", seed) : "off", result.total_cost,
                          -result.total_cost)
                  .c_str());
  if (summary.contains("constraints"))
    print_violations(summary["constraints"]);
  std::printf("results in %s\n", out.string().c_str());
  return options.plot ? draw_rollout_plots("simulate", *experiment, controller_name, scenario_name,
                                           trajectory, out)
                      : 0;
}

int validate(const std::string& file, bool no_setpoint_check) {
  const auto experiment = Experiment::load(file);
  for (const auto& warning : experiment->warnings())
    std::fprintf(stderr, "warning: %s\n", warning.c_str());
  warn_unreachable_setpoints(*experiment, {}, "", no_setpoint_check);
  std::printf("%s\n", fmt::format("{}: valid ({} scenario(s), {} controller(s), plant '{}')", file,
                                  experiment->scenarios().size(), experiment->controllers().size(),
                                  experiment->plant_plugin())
                          .c_str());
  return 0;
}

int list_plugins() {
  PluginLoader loader;
  const PluginScan scan = loader.scan();
  const std::vector<std::string> header{"KIND", "NAME", "VERSION", "FILE"};
  std::vector<std::vector<std::string>> rows{header};
  for (const auto& p : scan.plugins)
    rows.push_back({plugin_kind_name(p.kind), p.name, p.version, p.file.string()});
  std::vector<std::size_t> widths(header.size(), 0);
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c)
      widths[c] = std::max(widths[c], row[c].size());
  }
  for (const auto& row : rows) {
    // Columns as wide as their longest entry, two spaces apart; the last one unpadded.
    std::string line;
    for (std::size_t c = 0; c + 1 < row.size(); ++c)
      line += fmt::format("{:<{}}  ", row[c], widths[c]);
    line += row.back();
    std::printf("%s\n", line.c_str());
  }
  if (!scan.unusable.empty()) {
    std::printf("\nunusable (skipped):\n");
    for (const auto& file : scan.unusable)
      std::printf("  %s: %s\n", file.file.string().c_str(), file.problem.c_str());
  }
  std::printf("\nsearched:");
  for (const auto& d : loader.search_directories())
    std::printf(" %s", d.string().c_str());
  std::printf("\n");
  return 0;
}

}  // namespace

void register_simulate(CommandRegistry& commands) {
  const auto options = std::make_shared<SimulateOptions>();
  CLI::App& command = commands.add(
      "simulate", "Run one controller through one scenario; write trajectory.csv and summary.json",
      [options] { return simulate(*options); });
  command.add_option("experiment", options->experiment, "Experiment file (YAML)")->required();
  command.add_option("--controller", options->controller, "Controller to run");
  command.add_option("--scenario", options->scenario, "Scenario to run");
  command.add_option("--noise", options->noise, "Measurement noise")
      ->check(CLI::IsMember({"on", "off"}));
  command.add_option("--seed", options->seed, "Seed of the noise")
      ->check(whole_number(0, kAnySeed, "a seed"));
  command.add_option("--out", options->out, "Output folder")->check(folder());
  command.add_flag("--force", options->force, "Overwrite existing results");
  command.add_flag("--plot", options->plot, "Also draw plots/ with gnuplot, as run does");
  add_setpoint_check_flag(command, options->no_setpoint_check);
}

void register_validate(CommandRegistry& commands) {
  const auto experiment = std::make_shared<std::string>();
  const auto no_setpoint_check = std::make_shared<bool>(false);
  CLI::App& command = commands.add(
      "validate", "Check an experiment file without running it",
      [experiment, no_setpoint_check] { return validate(*experiment, *no_setpoint_check); });
  command.add_option("experiment", *experiment, "Experiment file (YAML)")->required();
  add_setpoint_check_flag(command, *no_setpoint_check);
}

void register_plugins(CommandRegistry& commands) {
  commands.add("plugins", "List every plugin found, and where", [] { return list_plugins(); });
}

}  // namespace gs::cli
