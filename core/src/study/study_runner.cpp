#include <chrono>
#include <numeric>

#include <fmt/format.h>

#include "distributed/distributed.hpp"
#include "gainsched/closed_loop.hpp"
#include "gainsched/error.hpp"
#include "gainsched/experiment.hpp"
#include "gainsched/random.hpp"
#include "gainsched/study.hpp"
#include "training_record.hpp"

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
  const bool keeps_progress = !options.progress_dir.empty();
  if (keeps_progress)
    fs::create_directories(options.progress_dir);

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
      TrainingSpec spec = *specs[c];
      spec.seed += k;
      StudyPolicy policy;
      policy.controller = name;
      policy.seed_index = k;
      policy.training_seed = spec.seed;
      policy.trained = true;
      const fs::path record = options.progress_dir / fmt::format("{}-seed{}.json", name, k);
      const fs::path checkpoint =
          options.progress_dir / fmt::format("{}-seed{}.checkpoint.json", name, k);
      if (keeps_progress && options.resume && fs::exists(record)) {
        policy.training = detail::read_training_record(record, experiment.name(), name, spec);
        log(fmt::format("{}: seed {} ({}/{}) taken from {}: best cost {:.6g}", name, spec.seed,
                        k + 1, plan.seeds, record.string(), policy.training.best_cost));
      } else {
        TrainingRunOptions run;
        run.threads = options.threads;
        if (keeps_progress) {
          run.checkpoint_file = checkpoint;
          if (options.resume && fs::exists(checkpoint)) {
            run.resume_from = read_checkpoint(checkpoint);
            log(fmt::format("{}: seed {} continues from {} at batch {}", name, spec.seed,
                            checkpoint.string(), run.resume_from->next_batch));
          }
          run.warning = [&log](const std::string& message) { log("warning: " + message); };
        }
        policy.training = train(experiment, name, spec, run);
        if (keeps_progress && distributed::is_root()) {
          detail::write_training_record(record, experiment.name(), name, spec, policy.training);
          // The record now holds the training: its checkpoint is of no further use.
          std::error_code ignored;
          fs::remove(checkpoint, ignored);
        }
      }
      policy.parameters = policy.training.best;
      log(
          fmt::format("{}: seed {} ({}/{}) trained with {}: best cost {:.6g} after {} evaluations "
                      "in {:.1f} s{}",
                      name, spec.seed, k + 1, plan.seeds, spec.optimizer, policy.training.best_cost,
                      policy.training.evaluations, policy.training.seconds,
                      policy.training.failures
                          ? fmt::format(", {} failed evaluations", policy.training.failures)
                          : std::string()));
      result.policies.push_back(std::move(policy));
    }
  }

  for (const auto& policy : result.policies) {
    ClosedLoop loop(experiment.plant(), experiment.loop(), experiment.integrator(),
                    experiment.create_controller(policy.controller));
    loop.controller().set_parameters(policy.parameters);
    for (const auto& scenario_name : plan.test_scenarios) {
      const Scenario& scenario = experiment.scenario(scenario_name);
      StudyEvaluation evaluation;
      evaluation.controller = policy.controller;
      evaluation.seed_index = policy.seed_index;
      evaluation.scenario = scenario_name;
      evaluation.first_rollout = Trajectory(loop.trajectory_columns());
      for (std::size_t rep = 0; rep < plan.reps; ++rep) {
        // The same noise for every policy: rollout `rep` is a paired comparison.
        const std::uint64_t seed = derive_seed(plan.seed, {rep});
        try {
          const EpisodeResult episode =
              loop.run(scenario, seed, plan.noise, rep == 0 ? &evaluation.first_rollout : nullptr);
          evaluation.rewards.push_back(-episode.total_cost);
        } catch (const IntegrationError& e) {
          ++evaluation.failed_reps;
          log(fmt::format("{} seed {} on {}: rollout {} failed: {}", policy.controller,
                          policy.seed_index, scenario_name, rep, e.what()));
        }
      }
      evaluation.mean_reward =
          evaluation.rewards.empty()
              ? std::nan("")
              : std::accumulate(evaluation.rewards.begin(), evaluation.rewards.end(), 0.0) /
                    static_cast<double>(evaluation.rewards.size());
      result.evaluations.push_back(std::move(evaluation));
    }
  }
  log(fmt::format("evaluated {} polic(ies) on {} scenario(s), {} rollouts each",
                  result.policies.size(), plan.test_scenarios.size(), plan.reps));
  result.seconds = seconds_since(started);
  return result;
}

}  // namespace gs
