// `gainsched analyze optimal EXPERIMENT --scenario S`: the optimal bound of a scenario
// (gainsched/engine/optimal_control/optimal_bound.hpp): inputs.csv, trajectory.csv (simulate's
// columns) and summary.json with the cost.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "analyze_command.hpp"
#include "gainsched/csv.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/optimal_control/optimal_bound.hpp"
#include "gainsched/engine/optimal_control/optimal_bound_report.hpp"
#include "gainsched/error.hpp"
#include "output.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

int analyze_optimal(const AnalyzeOptions& options) {
  const auto experiment = Experiment::load(options.experiment);
  const std::string scenario_name =
      options.scenario.empty() ? experiment->simulate_defaults().scenario : options.scenario;
  const Scenario& scenario = experiment->scenario(scenario_name);
  check_optimal_bound_problem(*experiment, scenario);
  const fs::path out =
      options.out.empty()
          ? default_output_folder(experiment->name(), "analyze-optimal-" + scenario_name)
          : fs::path(options.out);
  const OutputClaim claim =
      prepare_output(out, {"inputs.csv", "trajectory.csv", "summary.json"}, options.force);
  const auto started = std::chrono::steady_clock::now();
  OptimalBoundSettings settings;
  if (!options.integrator.empty() && options.integrator != "auto") {
    const auto names = method_names();
    if (std::find(names.begin(), names.end(), options.integrator) == names.end()) {
      throw ConfigError(fmt::format("--integrator: expected auto or one of {}, got '{}'",
                                    fmt::join(names, ", "), options.integrator));
    }
    IntegratorSettings forced = experiment->integrator();
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == options.integrator)
        forced.method = static_cast<IntegrationMethod>(i);
    }
    settings.integrator = ModelIntegratorSettings{false, forced};
  }
  if (options.starts != "constant" && options.starts != "steady_states") {
    throw ConfigError(
        fmt::format("--starts: expected constant or steady_states, got '{}'", options.starts));
  }
  settings.steady_state_starts = options.starts == "steady_states";
  for (const std::string& held : options.hold) {
    const std::size_t equals = held.find('=');
    const Plant& plant = experiment->plant();
    std::size_t index = 0;
    double value = 0.0;
    try {
      if (equals == std::string::npos)
        throw ConfigError("");
      index = plant.input_index(held.substr(0, equals));
      const std::optional<double> parsed = parse_decimal(held.substr(equals + 1));
      if (!parsed)
        throw ConfigError("");
      value = *parsed;
    } catch (const std::exception&) {
      throw ConfigError(fmt::format(
          "--hold: expected NAME=VALUE with NAME an input of plant '{}' and VALUE a number, "
          "got '{}'",
          experiment->plant_plugin(), held));
    }
    const InputInfo& info = plant.inputs()[index];
    if (!(value >= info.lower && value <= info.upper)) {
      throw ConfigError(fmt::format("--hold: {} = {} is outside the input's bounds [{}, {}]",
                                    info.name, value, info.lower, info.upper));
    }
    settings.held_inputs.emplace_back(index, value);
  }
  const OptimalBound bound = optimal_bound(*experiment, scenario, settings);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  write_optimal_bound(
      *experiment, bound,
      optimal_bound_summary(*experiment, options.experiment, scenario_name, bound, seconds), out);
  // Said only with constraints: without, the line is what it always was.
  const std::size_t limits = scenario.constraints.size();
  const std::string within =
      limits == 0 ? std::string()
                  : fmt::format(", within the {} declared constraint{} as hard limits", limits,
                                limits == 1 ? "" : "s");
  std::printf("%s\n",
              fmt::format("optimal bound on {} ({} steps, noise off{}): total cost {:.10g}, "
                          "reward {:.10g}",
                          scenario_name, scenario.total_steps(), within, bound.cost.total_cost,
                          -bound.cost.total_cost)
                  .c_str());
  std::printf("results in %s\n", out.string().c_str());
  return 0;
}

}  // namespace gs::cli
