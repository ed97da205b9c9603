// Pure random search: candidates drawn uniformly in the box, batch by batch, until the budget is
// spent. The baseline every other optimizer should beat, and the first stage of the paper's
// hybrid.
//
// settings:
//   batch_size: candidates per ask() (default 30)
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "gainsched/bounded_settings.hpp"
#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/optimizer.hpp"
#include "gainsched/plugin.hpp"
#include "gainsched/random.hpp"

namespace gs::optimizers {
namespace {

class RandomSearch final : public Optimizer {
 public:
  explicit RandomSearch(const OptimizerArgs& args) : random_(0) {
    args.settings.allow_only({"batch_size"});
    batch_size_ = count_setting(args.settings, "batch_size", batch_size_,
                                limits::optimizer_population, "limits::optimizer_population");
  }

  void start(const SearchBox& box, std::uint64_t seed, std::size_t evaluation_budget) override {
    check_search_box(box, "random_search");
    box_ = box;
    random_.reseed(seed);
    budget_ = evaluation_budget;
    evaluations_ = 0;
    best_cost_ = std::numeric_limits<double>::infinity();
    best_ = box.centre();
  }

  bool finished() const override { return evaluations_ >= budget_; }

  std::vector<Candidate> ask() override {
    const std::size_t count = std::min(batch_size_, budget_ - evaluations_);
    std::vector<Candidate> batch(count, Candidate(box_.dimension()));
    for (auto& candidate : batch) {
      for (std::size_t i = 0; i < candidate.size(); ++i) {
        candidate[i] = random_.uniform(box_.lower[i], box_.upper[i]);
      }
    }
    // A warm start: the first batch begins with the starting points (drawn over, so the other
    // candidates stay as without them).
    if (evaluations_ == 0)
      put_starting_points(box_, batch);
    return batch;
  }

  void tell(std::span<const Candidate> candidates, std::span<const double> costs) override {
    if (candidates.size() != costs.size()) {
      throw Error(fmt::format("random_search: told {} costs for {} candidates", costs.size(),
                              candidates.size()));
    }
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      // NaN costs (failed evaluations) never become the best.
      if (costs[i] < best_cost_) {
        best_cost_ = costs[i];
        best_ = candidates[i];
      }
    }
    evaluations_ += candidates.size();
  }

  const Candidate& best_candidate() const override { return best_; }
  double best_cost() const override { return best_cost_; }
  std::size_t evaluations() const override { return evaluations_; }

  nlohmann::json save_state() const override {
    nlohmann::json state = saved_state_header("random_search", 1, settings_json(), box_);
    state.update(saved_progress_json({budget_, evaluations_, best_cost_}));
    state.update({{"best", exact_json(std::span<const double>(best_))},
                  {"random", random_state_json(random_)}});
    return state;
  }

  void load_state(const nlohmann::json& state) override {
    load_saved_state("random_search", [&] {
      check_saved_state_header(state, "random_search", 1, settings_json());
      // Everything is read before anything is replaced, so a bad state leaves this one intact.
      SearchBox box = saved_search_box(state, "random_search");
      Candidate best = exact_doubles(state.at("best"), "random_search best");
      if (best.size() != box.lower.size())
        throw Error("random_search: the saved box and best candidate do not fit together");
      const Random random = saved_random(state);
      const SavedProgress progress = saved_progress(state, "random_search");
      box_ = std::move(box);
      best_ = std::move(best);
      random_ = random;
      budget_ = progress.budget;
      evaluations_ = progress.evaluations;
      best_cost_ = progress.best_cost;
    });
  }

 private:
  nlohmann::json settings_json() const { return {{"batch_size", batch_size_}}; }

  std::size_t batch_size_ = 30;
  SearchBox box_;
  Random random_;
  std::size_t budget_ = 0;
  std::size_t evaluations_ = 0;
  Candidate best_;
  double best_cost_ = std::numeric_limits<double>::infinity();
};

}  // namespace
}  // namespace gs::optimizers

GAINSCHED_EXPORT_OPTIMIZER(gs::optimizers::RandomSearch, "random_search", "1.0.0",
                           "uniform random search in the box, batch by batch")
