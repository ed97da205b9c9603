#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "drawn_plant_bounds.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/optimal_control/optimal_bound.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/error.hpp"
#include "policy_evaluation.hpp"
#include "study_trainings.hpp"

namespace gs {

namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

StudyResult run_study(const Experiment& experiment, const StudyPlan& plan, std::size_t threads,
                      const StudyLog& log) {
  StudyRunOptions options;
  options.threads = threads;
  options.log = log;
  return run_study(experiment, plan, options);
}

StudyResult run_study(const Experiment& experiment, const StudyPlan& plan,
                      const StudyRunOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  const StudyLog& log = options.log;
  StudyResult result;
  result.plan = plan;

  // Check every training before the first one starts: a typo in a budget should not surface
  // after an hour of work.
  std::vector<std::optional<TrainingSpec>> specs;
  for (const auto& name : plan.controllers) {
    const ControllerSpec& spec = experiment.controller_spec(name);
    specs.push_back(spec.training ? std::optional(experiment.training(name, plan.budget))
                                  : std::nullopt);
  }
  if (!options.progress_dir.empty())
    create_folder(options.progress_dir);

  std::vector<detail::StudyTraining> trainings;
  for (std::size_t c = 0; c < plan.controllers.size(); ++c) {
    const std::string& name = plan.controllers[c];
    if (!specs[c]) {
      StudyPolicy policy;
      policy.controller = name;
      policy.parameters = experiment.create_controller(name)->parameters();
      result.policies.push_back(std::move(policy));
      log(fmt::format("{}: fixed parameters (no training section)", name));
      continue;
    }
    for (std::size_t k = 0; k < plan.seeds; ++k) {
      detail::StudyTraining training;
      training.policy = result.policies.size();
      training.controller = name;
      training.seed_index = k;
      training.seeds = plan.seeds;
      training.spec = *specs[c];
      training.spec.seed += k;
      StudyPolicy policy;
      policy.controller = name;
      policy.seed_index = k;
      policy.training_seed = training.spec.seed;
      policy.trained = true;
      result.policies.push_back(std::move(policy));
      trainings.push_back(std::move(training));
    }
  }
  detail::run_trainings(experiment, trainings, options, result.policies);
  result.evaluations =
      detail::evaluate_policies(experiment, plan, result.policies, options.threads, log);
  log(fmt::format("evaluated {} polic(ies) on {} scenario(s), {} rollouts each",
                  result.policies.size(), plan.test_scenarios.size(), plan.reps));
  if (plan.optimal_bound) {
    for (const auto& name : plan.test_scenarios) {
      const Scenario& scenario = experiment.scenario(name);
      if (!scenario.sampled_parameters.empty()) {
        result.optimal_bound_costs.push_back(std::nan(""));
        result.optimal_bound_draws.push_back(
            detail::optimal_bound_rewards_per_draw(experiment, scenario, plan, log));
        log(fmt::format("optimal bound on {}: one per drawn plant, {} plants", name, plan.reps));
        continue;
      }
      result.optimal_bound_draws.emplace_back();
      result.optimal_bound_costs.push_back(optimal_bound(experiment, scenario).cost.total_cost);
      log(fmt::format("optimal bound on {}: reward {:.6g}", name,
                      -result.optimal_bound_costs.back()));
    }
  }
  result.seconds = seconds_since(started);
  return result;
}

}  // namespace gs
