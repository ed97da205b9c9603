// `gainsched analyze optimal EXPERIMENT --scenario S`: the optimal bound of a scenario
// (gainsched/engine/optimal_control/optimal_bound.hpp): inputs.csv, trajectory.csv (simulate's
// columns) and summary.json with the cost.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analyze_command.hpp"
#include "gainsched/csv.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/optimal_control/optimal_bound.hpp"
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
  const OptimalBound bound = optimal_bound(*experiment, scenario);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  write_file_atomically(path_inside(out, "inputs.csv"),
                        inputs_csv(experiment->plant(), bound.inputs));
  bound.trajectory.write_csv(path_inside(out, "trajectory.csv"));
  nlohmann::json solves = nlohmann::json::array();
  for (const auto& s : bound.solves) {
    solves.push_back({{"status", std::string(status_name(s.status))},
                      {"iterations", s.iterations},
                      {"objective", s.objective},
                      {"dual_infeasibility", s.dual_infeasibility},
                      {"constraint_violation", s.constraint_violation},
                      {"complementarity", s.complementarity}});
  }
  nlohmann::json summary{{"gainsched_version", kVersion},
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
  if (!scenario.constraints.empty()) {
    nlohmann::json limits = nlohmann::json::array();
    for (const Constraint& c : scenario.constraints)
      limits.push_back(c.describe());
    summary["constraints_held_hard"] = limits;
  }
  write_file_atomically(path_inside(out, "summary.json"), summary.dump(2) + "\n");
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
