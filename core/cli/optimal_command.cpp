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
#include <nlohmann/json.hpp>

#include "analyze_command.hpp"
#include "gainsched/csv.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/optimal_control/optimal_bound.hpp"
#include "gainsched/error.hpp"
#include "gainsched/version.hpp"
#include "output.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

namespace {

std::string inputs_csv(const Plant& plant, const InputSequence& inputs) {
  std::vector<std::string> header{"sub_episode", "step"};
  for (const auto& input : plant.inputs())
    header.push_back(input.name);
  std::string text = csv_row(header);
  const std::size_t m = inputs.input_count;
  for (std::size_t i = 0; i < inputs.sub_episodes.size(); ++i) {
    const auto& rows = inputs.sub_episodes[i];
    for (std::size_t k = 0; k < rows.size() / m; ++k) {
      text += fmt::format("{},{}", i, k);
      for (std::size_t j = 0; j < m; ++j)
        text += fmt::format(",{:.17g}", rows[k * m + j]);
      text += "\n";
    }
  }
  return text;
}

}  // namespace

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

  write_file_atomically(path_inside(out, "inputs.csv"),
                        inputs_csv(experiment->plant(), bound.inputs));
  bound.trajectory.write_csv(path_inside(out, "trajectory.csv"));
  nlohmann::json solves = nlohmann::json::array();
  for (std::size_t i = 0; i < bound.solves.size(); ++i) {
    const SolveOutcome& s = bound.solves[i];
    solves.push_back({{"status", std::string(status_name(s.status))},
                      {"model_integrator", describe(bound.integrators[i])},
                      {"iterations", s.iterations},
                      {"objective", s.objective},
                      {"dual_infeasibility", s.dual_infeasibility},
                      {"constraint_violation", s.constraint_violation},
                      {"complementarity", s.complementarity}});
  }
  const nlohmann::json summary{
      {"gainsched_version", kVersion},
      {"experiment", experiment->name()},
      {"experiment_file", fs::absolute(options.experiment).string()},
      {"analysis", "optimal"},
      {"scenario", scenario_name},
      {"noise", false},
      {"integrator", std::string(method_name(experiment->integrator().method))},
      {"steps", scenario.total_steps()},
      {"time_unit", std::string(experiment->plant().time_unit())},
      {"dt", experiment->loop().dt},
      {"total_cost", bound.cost.total_cost},
      {"reward", -bound.cost.total_cost},
      {"sub_episode_costs", bound.cost.sub_episode_costs},
      {"solves", solves},
      {"wall_seconds", seconds}};
  write_file_atomically(path_inside(out, "summary.json"), summary.dump(2) + "\n");
  std::printf("%s\n", fmt::format("optimal bound on {} ({} steps, noise off): total cost {:.10g}, "
                                  "reward {:.10g}",
                                  scenario_name, scenario.total_steps(), bound.cost.total_cost,
                                  -bound.cost.total_cost)
                          .c_str());
  std::printf("results in %s\n", out.string().c_str());
  return 0;
}

}  // namespace gs::cli
