#pragma once
// An optimizer minimises a cost over a box through ask/tell: ask() proposes candidates, the
// engine evaluates them (in parallel, wherever it likes), tell() hands back their costs.
// The optimizer never calls the cost itself, which is what lets evaluation be distributed.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/random.hpp"

namespace gs {

class ConfigNode;

/// What an optimizer plugin's constructor receives.
struct OptimizerArgs {
  const ConfigNode& settings;  ///< the optimizer's `settings:` section (may be empty)
};

struct SearchBox {
  std::vector<double> lower;
  std::vector<double> upper;
  /// Points to evaluate first, each inside the box (a warm start, `training.start: configured`):
  /// DE and PSO put them in their first population, random search and pagmo in their first batch.
  std::vector<std::vector<double>> starting_points = {};
  std::size_t dimension() const { return lower.size(); }
  /// The middle of the box: an optimizer's best candidate before any cost is told.
  std::vector<double> centre() const;
};

using Candidate = std::vector<double>;

/// Replaces the first candidates of `batch` by the box's starting points, as many as fit: a warm
/// start that leaves the other candidates as they were drawn.
void put_starting_points(const SearchBox& box, std::vector<Candidate>& batch);

/// Throws gs::Error, prefixed by `optimizer`, unless `box` has as many lower as upper bounds, at
/// least one, each finite with lower <= upper: what every optimizer's start() must refuse.
void check_search_box(const SearchBox& box, std::string_view optimizer);

/// Throws Error, prefixed by `optimizer`, for an ask() before start() or a second ask() while
/// the `asked` candidates of the last one wait for their costs.
void check_ask(std::string_view optimizer, bool started, std::size_t asked);
/// Throws Error, prefixed by `optimizer`, unless tell() got one cost per candidate, and as many
/// as the last ask() returned (`asked`).
void check_tell(std::string_view optimizer, std::size_t candidates, std::size_t costs,
                std::size_t asked);

class Optimizer {
 public:
  virtual ~Optimizer();

  /// Starts a fresh run over `box` with at most `evaluation_budget` cost evaluations.
  /// The same seed gives the same sequence of candidates.
  virtual void start(const SearchBox& box, std::uint64_t seed, std::size_t evaluation_budget) = 0;
  /// True once the budget is spent or the method has converged.
  virtual bool finished() const = 0;
  /// The next batch of candidates, each inside the box.
  virtual std::vector<Candidate> ask() = 0;
  /// The costs (lower is better) of the batch the last ask() returned, in the same order.
  virtual void tell(std::span<const Candidate> candidates, std::span<const double> costs) = 0;

  virtual const Candidate& best_candidate() const = 0;
  virtual double best_cost() const = 0;
  virtual std::size_t evaluations() const = 0;

  /// Everything needed to continue the run bit for bit: the box, budget, counters, populations,
  /// bests and random engine states. Called between a tell() and the next ask() (training
  /// checkpoints). Throws Error when the optimizer cannot do it; that is the default.
  virtual nlohmann::json save_state() const;
  /// Replaces the whole run state with one save_state() returned, on an optimizer built with the
  /// same settings (the trainer checks that). The next ask() returns what the saved optimizer's
  /// next ask() would have. No start() is needed before it. Throws Error for a state that is not
  /// this optimizer's or does not fit its settings; the default throws like save_state().
  virtual void load_state(const nlohmann::json& state);

 protected:
  Optimizer() = default;
};

// Exact JSON for optimizer states. nlohmann::json writes a finite double so that it parses back to
// the same bits, but writes inf and NaN as null; these helpers keep those as strings ("inf",
// "-inf", "nan(0x7ff8000000000000)" with the bit pattern), so a restored state is bitwise equal.
nlohmann::json exact_json(double value);
nlohmann::json exact_json(std::span<const double> values);
nlohmann::json exact_json(const std::vector<Candidate>& candidates);
/// The inverse of exact_json; throws Error naming `what` for anything else.
double exact_double(const nlohmann::json& value, const char* what);
std::vector<double> exact_doubles(const nlohmann::json& values, const char* what);
std::vector<Candidate> exact_candidates(const nlohmann::json& values, const char* what);
nlohmann::json random_state_json(const Random& random);
void load_random_state(Random& random, const nlohmann::json& state);

// What every save_state() writes first and every load_state() checks first.
/// {"optimizer", "version", "settings"} and the box ("lower", "upper", exact), to which
/// save_state() adds its run state.
nlohmann::json saved_state_header(std::string_view optimizer, int version, nlohmann::json settings,
                                  const SearchBox& box);
/// Throws Error, prefixed by `optimizer`, unless `state` is `optimizer`'s of `version`, saved with
/// exactly `settings`: the settings decide every later candidate, so a state saved under others
/// cannot continue.
void check_saved_state_header(const nlohmann::json& state, std::string_view optimizer, int version,
                              const nlohmann::json& settings);
/// The box a state saved as "lower" and "upper", refused as check_search_box() refuses a box.
SearchBox saved_search_box(const nlohmann::json& state, std::string_view optimizer);
/// What every run counts, as save_state() writes it next to the header.
struct SavedProgress {
  std::size_t budget = 0;       ///< "budget": the evaluation budget of start()
  std::size_t evaluations = 0;  ///< "evaluations": the costs told so far
  double best_cost = 0.0;       ///< "best_cost", exact: the lowest of them
};
/// {"budget", "evaluations", "best_cost"}, to update a saved state with.
nlohmann::json saved_progress_json(const SavedProgress& progress);
/// The progress `state` saved (a bad best cost reported as "<optimizer> best_cost").
SavedProgress saved_progress(const nlohmann::json& state, std::string_view optimizer);
/// The random engine `state` saved as "random" (random_state_json).
Random saved_random(const nlohmann::json& state);

/// What every search run holds: its box, its random stream, its progress and its best candidate.
/// An optimizer derives its run state from this, sets it in start() with begin(), and lets
/// load_state() read a whole new one before it replaces the old, so a bad state leaves the
/// optimizer as it was.
struct SearchRun {
  SearchBox box;
  Random random{0};
  SavedProgress progress{.best_cost = std::numeric_limits<double>::infinity()};
  Candidate best;
  /// A new run over `search_box`: the stream reseeded with `seed`, `budget` evaluations to go,
  /// none done, the best candidate the box's centre (at an infinite cost).
  void begin(const SearchBox& search_box, std::uint64_t seed, std::size_t budget);
};
/// Runs `read_then_replace`, which reads and checks the whole state before it replaces anything
/// (so a bad state leaves the optimizer as it was), and turns a missing or mistyped field into
/// Error("<optimizer>: not a valid saved state: ...").
template <class ReadThenReplace>
void load_saved_state(std::string_view optimizer, ReadThenReplace&& read_then_replace);

[[noreturn]] void throw_invalid_saved_state(std::string_view optimizer, const char* reason);

template <class ReadThenReplace>
void load_saved_state(std::string_view optimizer, ReadThenReplace&& read_then_replace) {
  try {
    read_then_replace();
  } catch (const nlohmann::json::exception& e) {
    throw_invalid_saved_state(optimizer, e.what());
  }
}

}  // namespace gs
