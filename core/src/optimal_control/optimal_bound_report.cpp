#include "gainsched/engine/optimal_control/optimal_bound_report.hpp"

#include <fmt/format.h>

#include "gainsched/csv.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/loop/parameter_sampling.hpp"
#include "gainsched/integrator_choice.hpp"
#include "gainsched/version.hpp"

namespace gs {

namespace fs = std::filesystem;

std::string optimal_inputs_csv(const Plant& plant, const InputSequence& inputs) {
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

nlohmann::json optimal_bound_summary(const Experiment& experiment, const fs::path& experiment_file,
                                     const std::string& scenario, const OptimalBound& bound,
                                     double wall_seconds) {
  nlohmann::json solves = nlohmann::json::array();
  for (std::size_t i = 0; i < bound.solves.size(); ++i) {
    const SolveOutcome& s = bound.solves[i];
    solves.push_back({{"status", std::string(status_name(s.status))},
                      {"model_integrator", describe(bound.integrators[i])},
                      {"start", bound.starts[i]},
                      {"starts_tried", bound.start_count[i]},
                      {"iterations", s.iterations},
                      {"objective", s.objective},
                      {"dual_infeasibility", s.dual_infeasibility},
                      {"constraint_violation", s.constraint_violation},
                      {"complementarity", s.complementarity}});
  }
  nlohmann::json summary{{"gainsched_version", kVersion},
                         {"experiment", experiment.name()},
                         {"experiment_file", fs::absolute(experiment_file).string()},
                         {"analysis", "optimal"},
                         {"scenario", scenario},
                         {"noise", false},
                         {"integrator", std::string(method_name(experiment.integrator().method))},
                         {"steps", experiment.scenario(scenario).total_steps()},
                         {"time_unit", std::string(experiment.plant().time_unit())},
                         {"dt", experiment.loop().dt},
                         {"total_cost", bound.cost.total_cost},
                         {"reward", -bound.cost.total_cost},
                         {"sub_episode_costs", bound.cost.sub_episode_costs},
                         {"solves", solves},
                         {"wall_seconds", wall_seconds}};
  {
    // The bound is the simulated plant's: with the scenario's own parameters, not the nominal
    // model's.
    const Scenario& bounded = experiment.scenario(scenario);
    const std::vector<double>& nominal = experiment.loop().parameters;
    nlohmann::json varied = nlohmann::json::object();
    for (const std::size_t p : varied_parameters(bounded, nominal)) {
      nlohmann::json values = nlohmann::json::array();
      for (const SubEpisode& sub : bounded.sub_episodes)
        values.push_back(sub.parameters.empty() ? nominal[p] : sub.parameters[p]);
      varied[experiment.plant().parameters()[p].name] = std::move(values);
    }
    summary["plant_parameters"] = varied.empty() ? nlohmann::json("nominal") : varied;
  }
  if (const auto& constraints = experiment.scenario(scenario).constraints; !constraints.empty()) {
    nlohmann::json limits = nlohmann::json::array();
    for (const Constraint& c : constraints)
      limits.push_back(c.describe());
    summary["constraints_held_hard"] = limits;
  }
  return summary;
}

void write_optimal_bound(const Experiment& experiment, const OptimalBound& bound,
                         const nlohmann::json& summary, const fs::path& out) {
  write_file_atomically(path_inside(out, "inputs.csv"),
                        optimal_inputs_csv(experiment.plant(), bound.inputs));
  bound.trajectory.write_csv(path_inside(out, "trajectory.csv"));
  write_file_atomically(path_inside(out, "summary.json"), summary.dump(2) + "\n");
}

}  // namespace gs
