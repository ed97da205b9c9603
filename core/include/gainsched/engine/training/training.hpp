#pragma once
// Training: an optimizer tunes a controller's parameters to minimise its mean cost on training
// scenarios, with candidates evaluated in parallel.
//
// The fitness of a candidate is the mean, over `episodes` noisy returns, of the summed total
// cost of the training scenarios. The noise of return e of candidate m in batch t comes from
// derive_seed(seed, {t, m, e, scenario}), never from thread order, so a run gives bitwise the
// same result on 1 or N threads.
//
// Checkpoints: every `checkpoint_every` batches the trainer writes the optimizer's state, the
// learning curve and the failure count to a file (atomically). A run resumed from one continues
// with the next batch, and since the noise seeds depend only on (seed, batch, member, episode),
// it ends bitwise where the uninterrupted run would have.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/config.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/training/behaviour_cloning.hpp"
#include "gainsched/engine/training/constraint_penalty.hpp"
#include "gainsched/engine/training/thread_pool.hpp"
#include "gainsched/optimizer.hpp"
#include "gainsched/parameter_distribution.hpp"

namespace gs {

class Experiment;

/// The evaluation budget of a training whose `evaluations` is 0 (the optimizer's settings decide
/// when it ends): the optimizer is started with it, and the trainer refuses a batch beyond it.
inline constexpr std::size_t kMaxTrainingEvaluations = 10'000'000;

/// A controller's `training:` section, with a named budget applied.
struct TrainingSpec {
  std::string optimizer;  ///< plugin name or path
  ConfigNode optimizer_settings = ConfigNode::parse("{}", "(no settings)");  ///< `settings:`
  std::vector<std::string> scenarios;
  std::size_t episodes = 1;
  /// Cost evaluations allowed; 0 lets the optimizer's own settings decide when it ends, within
  /// kMaxTrainingEvaluations.
  std::size_t evaluations = 0;
  bool noise = true;
  /// The cost of an evaluation whose integration failed (it is counted and reported).
  double failure_cost = 1.0e6;
  /// `constraint_penalty:` what each rollout's violations add to its cost; none by default.
  std::optional<ConstraintPenalty> constraint_penalty;
  std::uint64_t seed = 0;
  /// `start: configured`: the controller's configured parameters are a starting point of the
  /// search (SearchBox::starting_points); `random` (the default): the optimizer's own start.
  bool start_configured = false;
  /// `start: cloned`: the network is fitted to a teacher's gains first, and the fitted weights
  /// are a starting point of the search (gainsched/engine/training/behaviour_cloning.hpp).
  std::optional<CloningSpec> cloning;
  /// `randomise: {parameters: {<name>: <distribution>}}`: domain randomisation. Every training
  /// episode draws the listed plant parameters afresh, from its own seed (so from the training
  /// seed), over each training scenario's plant (replacing a scenario's own distribution of the
  /// same parameter). Empty: the scenarios as they are.
  std::vector<ParameterDistribution> randomise;
  std::string budget;  ///< the budget applied, "" for none
  /// Batches between checkpoints (when the run has a checkpoint file); 0 writes none.
  std::size_t checkpoint_every = 10;
};

/// What a checkpoint must match to be resumed: the optimizer, its settings, the scenarios,
/// episodes, evaluations, noise, failure cost, constraint penalty, seed and budget. Not the thread
/// count (results do not depend on it) nor checkpoint_every.
nlohmann::json training_fingerprint(const TrainingSpec& spec);

/// Reads `training:` (with `budgets.<budget>` layered over it when `budget` is not empty).
TrainingSpec parse_training(const ConfigNode& training, const std::string& budget,
                            const Experiment& experiment);

/// Of a training's evaluations, how many had a rollout that violated any limit, and how many
/// one that violated a hard limit (ConstraintMonitor; docs/constraints.md, "Training").
struct ViolatingEvaluations {
  std::size_t any = 0;
  std::size_t hard = 0;
  bool operator==(const ViolatingEvaluations&) const = default;
};

/// Evaluates batches of candidates of one controller in parallel. This is the one place that
/// decides where evaluations run: on this process's threads and, in a distributed (MPI) run, on
/// every rank's threads.
///
/// Distributed, every rank constructs the evaluator (a collective step: a controller that cannot
/// be created on one rank is an error on all of them). Rank 0 (leads()) calls evaluate(), which
/// sends the batch to every rank, evaluates its own slice and gathers the others' costs; each
/// other rank calls serve(), which evaluates its slices until rank 0 calls finish() or fail().
/// Members are split in contiguous slices, and a member's cost depends only on its batch and
/// index, so the costs are bitwise those of a single process whatever the number of ranks.
class FitnessEvaluator {
 public:
  FitnessEvaluator(const Experiment& experiment, const std::string& controller,
                   const TrainingSpec& spec, std::size_t threads);
  ~FitnessEvaluator();

  /// The costs of `candidates`, batch number `batch` (which seeds their noise). On rank 0 only.
  /// An error on any rank (other than an integration failure) is thrown here, naming the rank.
  std::vector<double> evaluate(const std::vector<Candidate>& candidates, std::size_t batch);

  /// The fitness of one candidate, as evaluate() computes it, on the calling thread's worker 0
  /// (this process only).
  double evaluate_one(const Candidate& candidate, std::size_t batch, std::size_t member);

  /// Whether this process drives the evaluation: true unless it is a rank other than 0.
  bool leads() const;
  /// On the ranks other than 0: evaluates the slices rank 0 sends until it calls finish(),
  /// whose `result` it returns, or fail(), after which it throws distributed::PeerFailure.
  std::string serve();
  /// On rank 0: ends serve() on every other rank, handing it `result`. No-op in one process.
  void finish(const std::string& result);
  /// On rank 0, for an error that ends the run: ends serve() on every other rank with a
  /// failure of exit status `status` (the error itself is rank 0's to report).
  void fail(int status);

  ParameterSpace parameter_space() const;
  /// Failed evaluations so far, on every rank (on rank 0; elsewhere this rank's own).
  std::size_t failures() const;
  /// Evaluations so far that violated a limit, counted like failures(); none when no training
  /// scenario declares a constraint.
  std::optional<ViolatingEvaluations> violating() const;
  std::size_t threads() const { return pool_.size(); }

 private:
  /// `violated` is set when a rollout of the candidate violated a limit (a hard one).
  double fitness(ClosedLoop& loop, const Candidate& candidate, std::size_t batch,
                 std::size_t member, RolloutViolations& violated);
  /// Evaluates members [first, last) of `candidates` into costs[first, last) on this process's
  /// threads; returns the integration failures among them.
  std::size_t evaluate_slice(const std::vector<Candidate>& candidates, std::size_t batch,
                             std::size_t first, std::size_t last, std::vector<double>& costs);

  /// The training scenarios with TrainingSpec::randomise's distributions (randomised_).
  void randomise_scenarios();

  const TrainingSpec spec_;
  std::vector<const Scenario*> scenarios_;
  std::vector<Scenario> randomised_;  // reserved once: scenarios_ point into it
  ThreadPool pool_;
  std::vector<std::unique_ptr<ClosedLoop>> workers_;
  std::vector<std::size_t> failures_;        // per worker
  std::size_t remote_failures_ = 0;          // reported by the other ranks
  std::vector<std::size_t> violating_;       // per worker
  std::vector<std::size_t> hard_violating_;  // per worker
  ViolatingEvaluations remote_violating_;    // reported by the other ranks
  bool constrained_ = false;                 // some training scenario declares a constraint
  bool open_ = false;                        // rank 0: serve() is running on the other ranks
};

struct LearningCurvePoint {
  std::size_t batch = 0;
  std::size_t evaluations = 0;
  double best = std::numeric_limits<double>::infinity();  ///< best cost so far
  double batch_best = std::numeric_limits<double>::infinity();
  double batch_median = std::numeric_limits<double>::infinity();
  /// Wall-clock time since the run started (resumed runs include the time before the
  /// interruption). For progress reports only: it is the one value that differs between runs.
  double seconds = 0.0;
};

/// A training run stopped after a batch, everything needed to continue it bit for bit.
struct TrainingCheckpoint {
  /// 2: with the fingerprint.
  static constexpr int kFormatVersion = 2;
  std::string experiment;  ///< Experiment::name()
  std::string controller;
  nlohmann::json spec;                    ///< training_fingerprint() of the run's spec
  nlohmann::json parameters;              ///< {names, lower, upper} of the trained parameters
  std::size_t next_batch = 0;             ///< the batch the continuation starts with
  nlohmann::json optimizer_state;         ///< Optimizer::save_state()
  std::vector<LearningCurvePoint> curve;  ///< batches 0 .. next_batch - 1
  std::size_t failures = 0;               ///< failed evaluations so far
  /// Evaluations so far that violated a limit; set when a training scenario has constraints.
  std::optional<ViolatingEvaluations> violating;
  double seconds = 0.0;  ///< wall-clock time spent so far
  /// experiment_fingerprint(experiment, controller) of the run (fingerprint.hpp).
  nlohmann::json fingerprint;
};

nlohmann::json to_json(const TrainingCheckpoint& checkpoint);
/// Throws ConfigError, naming `source`, for anything that is not a checkpoint of this format.
TrainingCheckpoint checkpoint_from_json(const nlohmann::json& json, const std::string& source);
/// Reads a file to_json() wrote; ConfigError when it is missing, truncated or not a checkpoint.
TrainingCheckpoint read_checkpoint(const std::filesystem::path& file);
/// Throws ConfigError naming every difference between the checkpoint and this run (experiment,
/// controller, and each field of the training spec), so a resume never mixes two trainings.
void check_checkpoint_matches(const TrainingCheckpoint& checkpoint, const std::string& experiment,
                              const std::string& controller, const TrainingSpec& spec);
/// Throws ConfigError naming every part of the experiment that changed since the checkpoint
/// was written (the plant's settings, a scenario, the integrator, a plugin's version...):
/// `fingerprint` is experiment_fingerprint(experiment, controller) of this run.
void require_checkpoint_fingerprint(const TrainingCheckpoint& checkpoint,
                                    const nlohmann::json& fingerprint);

struct TrainingOutcome {
  Candidate best;
  double best_cost = std::numeric_limits<double>::infinity();
  std::vector<LearningCurvePoint> curve;
  std::size_t evaluations = 0;
  std::size_t failures = 0;
  /// Of the evaluations, those that violated a limit (a hard one); set when a training
  /// scenario declares a constraint.
  std::optional<ViolatingEvaluations> violating;
  double seconds = 0.0;
  std::size_t threads = 1;
  std::optional<std::size_t> resumed_at_batch;  ///< set when the run continued a checkpoint
  std::size_t checkpoints_written = 0;
  std::optional<CloningReport> cloning;  ///< with `start: cloned`: how well the start fits
};

/// Called after every batch; `budget` is the evaluation budget (0 when the optimizer decides).
using TrainingProgress = std::function<void(const LearningCurvePoint&, std::size_t budget)>;

/// How train() runs, as opposed to what it trains (the TrainingSpec).
struct TrainingRunOptions {
  std::size_t threads = 0;  ///< 0: every core
  TrainingProgress progress;
  /// Where to write checkpoints (every spec.checkpoint_every batches); empty: none.
  std::filesystem::path checkpoint_file;
  /// A checkpoint of this same training (check_checkpoint_matches) to continue from.
  std::optional<TrainingCheckpoint> resume_from;
  /// Told, once, when checkpoints were asked for but the optimizer cannot save its state; the
  /// run then goes on without them.
  std::function<void(const std::string&)> warning;
};

/// Trains `controller` of `experiment` as `spec` says. A resumed run gives the outcome, curve
/// included, of the uninterrupted one (but its own `seconds`).
TrainingOutcome train(const Experiment& experiment, const std::string& controller,
                      const TrainingSpec& spec, const TrainingRunOptions& options);

/// Trains `controller` of `experiment` as `spec` says, on `threads` threads (0: all cores),
/// without checkpoints.
TrainingOutcome train(const Experiment& experiment, const std::string& controller,
                      const TrainingSpec& spec, std::size_t threads,
                      const TrainingProgress& progress = {});

/// {"any": n, "hard": m}, and back (throws for anything else).
nlohmann::json to_json(const ViolatingEvaluations& violating);
ViolatingEvaluations violating_evaluations_from_json(const nlohmann::json& json);
/// "of the <evaluations> evaluations, <any> violated a constraint, <hard> a hard one".
std::string describe_violating(const ViolatingEvaluations& violating, std::size_t evaluations);

/// A learning curve and a training's outcome as JSON whose doubles read back to the same bits.
nlohmann::json to_json(const std::vector<LearningCurvePoint>& curve);
std::vector<LearningCurvePoint> learning_curve_from_json(const nlohmann::json& json);
nlohmann::json to_json(const TrainingOutcome& outcome);
/// The inverse of to_json(TrainingOutcome); throws for anything else.
TrainingOutcome training_outcome_from_json(const nlohmann::json& json);

}  // namespace gs
