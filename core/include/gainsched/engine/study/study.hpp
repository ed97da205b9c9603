#pragma once
// A study: every controller of an experiment trained for several seeds, every trained policy
// evaluated on every test scenario, and the comparison written as tables, CSV and plots.
//
// The `run:` section of an experiment file:
//   run:
//     controllers: [cirl, static_pid]   # default: every controller
//     test_scenarios: [test]            # required
//     seeds: 10                         # training seeds per controller (default 1)
//     reps: 10                          # noisy evaluation rollouts per policy and scenario
//     noise: true                       # noise of the evaluation rollouts
//     seed: 0                           # seed of the evaluation noise
// A controller with a `training:` section is trained with seeds s, s+1, ... (s: its training
// seed); one without is evaluated as configured, once. Rollout r of every policy sees the same
// noise (common random numbers), so differences between controllers are not noise.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/engine/loop/constraints.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/engine/training/training.hpp"

namespace gs {

class ConfigNode;
class Experiment;

struct StudyPlan {
  std::vector<std::string> controllers;
  std::vector<std::string> test_scenarios;
  std::size_t seeds = 1;
  std::size_t reps = 10;
  bool noise = true;
  std::uint64_t seed = 0;
  std::string budget;  ///< applied to every trained controller ("" for none)
  /// Also the optimal bound of each test scenario (optimal_control/optimal_bound.hpp) and every
  /// controller's gap to it (`run: {optimal_bound: true}`).
  bool optimal_bound = false;
};

/// Reads `run:`; ConfigError for unknown controllers or scenarios.
StudyPlan parse_study_plan(const ConfigNode& node, const Experiment& experiment);
/// Refuses a plan with no seed or no rep, or above limits::seeds, limits::reps or
/// limits::study_rollouts; `origin` (a file location, "--seeds 100", Python's "seeds=100")
/// starts the message.
void check_study_limits(const StudyPlan& plan, const std::string& origin);
/// The test rollouts of one policy on one scenario (`run.reps`, `evaluate --reps`, Python's
/// evaluate(reps=)): ConfigError "<origin>: expected at least 1 rep, found 0" or "<origin>: <n>
/// reps is more than the limit of <limits::reps> (limits::reps)".
void check_reps(std::size_t reps, const std::string& origin);

/// One trained (or fixed) policy of a controller.
struct StudyPolicy {
  std::string controller;
  std::size_t seed_index = 0;
  std::uint64_t training_seed = 0;
  bool trained = false;
  std::vector<double> parameters;
  TrainingOutcome training;  ///< empty unless trained
};

/// A policy's rollouts on one test scenario.
struct StudyEvaluation {
  std::string controller;
  std::size_t seed_index = 0;
  std::string scenario;
  std::vector<double> rewards;  ///< one per rep
  double mean_reward = 0.0;
  Trajectory first_rollout;  ///< rep 0
  std::size_t failed_reps = 0;
  /// Per rep that did not fail, one ViolationSummary per Scenario::constraints entry.
  std::vector<std::vector<ViolationSummary>> violations;
  /// Controller::statistics() over the rollouts (counts and samples, controller_statistics.hpp).
  nlohmann::json controller_statistics = nlohmann::json::object();
  /// With an estimator: estimator_summary() of its errors over the rollouts that did not fail,
  /// in rollout order; empty without one.
  nlohmann::json estimation = nlohmann::json::object();
};

struct StudyResult {
  StudyPlan plan;
  std::vector<StudyPolicy> policies;
  std::vector<StudyEvaluation> evaluations;
  /// The optimal bound's total cost, one per test scenario, when plan.optimal_bound.
  std::vector<double> optimal_bound_costs;
  double seconds = 0.0;
};

/// Progress messages ("training cirl seed 3/10 ..."), one line each.
using StudyLog = std::function<void(const std::string&)>;

/// How run_study() runs, as opposed to what it runs (the StudyPlan).
struct StudyRunOptions {
  std::size_t threads = 0;  ///< 0: every core
  StudyLog log = [](const std::string&) {};
  /// Where the study keeps a record of every training it has finished and the checkpoints
  /// (every `checkpoint_every` batches of its training section) of the one in progress; empty:
  /// nowhere, and a killed study starts again from nothing.
  std::filesystem::path progress_dir;
  /// Take the trainings recorded in progress_dir as they are and continue a checkpointed one,
  /// so that a study killed at any point ends with the results of an uninterrupted one.
  bool resume = false;
};

/// In a distributed run (docs/distributed.md) every rank calls this: the trainings are shared
/// out in teams of ranks and the evaluations over every rank, and rank 0 alone gets the
/// evaluations (the other ranks' results hold the policies only).
StudyResult run_study(const Experiment& experiment, const StudyPlan& plan,
                      const StudyRunOptions& options);

/// Trains and evaluates as `plan` says, on `threads` threads (0: every core), keeping no
/// progress.
StudyResult run_study(const Experiment& experiment, const StudyPlan& plan, std::size_t threads,
                      const StudyLog& log);

/// The plan as JSON, to check that a resumed study is the one that was started.
nlohmann::json to_json(const StudyPlan& plan);

/// The study's report as write_study() writes it: summary.json's document (test rewards per
/// controller and scenario, the gap to the optimal bound, control-metric medians, controller
/// statistics, trainings) and summary.md's text without its list of plots (drawn only by
/// write_study), for the CLI and Python alike.
struct StudyReport {
  nlohmann::json summary;
  std::string markdown;
};
StudyReport study_report(const Experiment& experiment, const StudyResult& result);

/// Writes summary.json, summary.md, metrics.csv, learning_curves.csv, trajectories/, policies
/// and plots/ into `out` (which must exist).
void write_study(const Experiment& experiment, const StudyResult& result,
                 const std::filesystem::path& out, const StudyLog& log);

}  // namespace gs
