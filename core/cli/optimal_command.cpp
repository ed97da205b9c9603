// `gainsched analyze optimal EXPERIMENT --scenario S`: the optimal bound of a scenario
// (gainsched/engine/optimal_control/optimal_bound.hpp): inputs.csv, trajectory.csv (simulate's
// columns) and summary.json with the cost.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "analyze_command.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/optimal_control/optimal_bound.hpp"
#include "gainsched/engine/optimal_control/optimal_bound_report.hpp"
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
  const OptimalBound bound = optimal_bound(*experiment, scenario);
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
