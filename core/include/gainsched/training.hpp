#pragma once
// Training: an optimizer tunes a controller's parameters to minimise its mean cost on training
// scenarios, with candidates evaluated in parallel.
//
// The fitness of a candidate is the mean, over `episodes` noisy returns, of the summed total
// cost of the training scenarios. The noise of return e of candidate m in batch t comes from
// derive_seed(seed, {t, m, e, scenario}), never from thread order, so a run gives bitwise the
// same result on 1 or N threads.

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "gainsched/closed_loop.hpp"
#include "gainsched/config.hpp"
#include "gainsched/optimizer.hpp"
#include "gainsched/thread_pool.hpp"

namespace gs {

class Experiment;

/// A controller's `training:` section, with a named budget applied.
struct TrainingSpec {
  std::string optimizer;          ///< plugin name or path
  ConfigNode optimizer_settings = ConfigNode::parse("{}", "(no settings)");  ///< `settings:`
  std::vector<std::string> scenarios;
  std::size_t episodes = 1;
  /// Cost evaluations allowed; 0 lets the optimizer's own settings decide when it ends.
  std::size_t evaluations = 0;
  bool noise = true;
  /// The cost of an evaluation whose integration failed (it is counted and reported).
  double failure_cost = 1.0e6;
  std::uint64_t seed = 0;
  std::string budget;  ///< the budget applied, "" for none
};

/// Reads `training:` (with `budgets.<budget>` layered over it when `budget` is not empty).
TrainingSpec parse_training(const ConfigNode& training, const std::string& budget,
                            const Experiment& experiment);

/// Evaluates batches of candidates of one controller in parallel. This is the one place that
/// decides where evaluations run.
class FitnessEvaluator {
 public:
  FitnessEvaluator(const Experiment& experiment, const std::string& controller,
                   const TrainingSpec& spec, std::size_t threads);
  ~FitnessEvaluator();

  /// The costs of `candidates`, batch number `batch` (which seeds their noise).
  std::vector<double> evaluate(const std::vector<Candidate>& candidates, std::size_t batch);

  /// The fitness of one candidate, as evaluate() computes it, on the calling thread's worker 0.
  double evaluate_one(const Candidate& candidate, std::size_t batch, std::size_t member);

  ParameterSpace parameter_space() const;
  std::size_t failures() const;
  std::size_t threads() const { return pool_.size(); }

 private:
  double fitness(ClosedLoop& loop, const Candidate& candidate, std::size_t batch,
                 std::size_t member);

  const TrainingSpec spec_;
  std::vector<const Scenario*> scenarios_;
  ThreadPool pool_;
  std::vector<std::unique_ptr<ClosedLoop>> workers_;
  std::vector<std::size_t> failures_;  // per worker
};

struct LearningCurvePoint {
  std::size_t batch = 0;
  std::size_t evaluations = 0;
  double best = std::numeric_limits<double>::infinity();  ///< best cost so far
  double batch_best = std::numeric_limits<double>::infinity();
  double batch_median = std::numeric_limits<double>::infinity();
  double seconds = 0.0;
};

struct TrainingOutcome {
  Candidate best;
  double best_cost = std::numeric_limits<double>::infinity();
  std::vector<LearningCurvePoint> curve;
  std::size_t evaluations = 0;
  std::size_t failures = 0;
  double seconds = 0.0;
  std::size_t threads = 1;
};

/// Called after every batch; `budget` is the evaluation budget (0 when the optimizer decides).
using TrainingProgress = std::function<void(const LearningCurvePoint&, std::size_t budget)>;

/// Trains `controller` of `experiment` as `spec` says, on `threads` threads (0: all cores).
TrainingOutcome train(const Experiment& experiment, const std::string& controller,
                      const TrainingSpec& spec, std::size_t threads,
                      const TrainingProgress& progress = {});

}  // namespace gs
