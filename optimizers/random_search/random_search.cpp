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
  explicit RandomSearch(const OptimizerArgs& args) {
    args.settings.allow_only({"batch_size"});
    batch_size_ = count_setting(args.settings, "batch_size", batch_size_,
                                limits::optimizer_population, "limits::optimizer_population");
  }

  void start(const SearchBox& box, std::uint64_t seed, std::size_t evaluation_budget) override {
    check_search_box(box, "random_search");
    search_.begin(box, seed, evaluation_budget);
  }

  bool finished() const override { return search_.progress.evaluations >= search_.progress.budget; }

  std::vector<Candidate> ask() override {
    const std::size_t count =
        std::min(batch_size_, search_.progress.budget - search_.progress.evaluations);
    std::vector<Candidate> batch(count, Candidate(search_.box.dimension()));
    for (auto& candidate : batch) {
      for (std::size_t i = 0; i < candidate.size(); ++i) {
        candidate[i] = search_.random.uniform(search_.box.lower[i], search_.box.upper[i]);
      }
    }
    // A warm start: the first batch begins with the starting points (drawn over, so the other
    // candidates stay as without them).
    if (search_.progress.evaluations == 0)
      put_starting_points(search_.box, batch);
    return batch;
  }

  void tell(std::span<const Candidate> candidates, std::span<const double> costs) override {
    if (candidates.size() != costs.size()) {
      throw Error(fmt::format("random_search: told {} costs for {} candidates", costs.size(),
                              candidates.size()));
    }
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      // NaN costs (failed evaluations) never become the best.
      if (costs[i] < search_.progress.best_cost) {
        search_.progress.best_cost = costs[i];
        search_.best = candidates[i];
      }
    }
    search_.progress.evaluations += candidates.size();
  }

  const Candidate& best_candidate() const override { return search_.best; }
  double best_cost() const override { return search_.progress.best_cost; }
  std::size_t evaluations() const override { return search_.progress.evaluations; }

  nlohmann::json save_state() const override {
    nlohmann::json state = saved_state_header("random_search", 1, settings_json(), search_.box);
    state.update(saved_progress_json(search_.progress));
    state.update({{"best", exact_json(std::span<const double>(search_.best))},
                  {"random", random_state_json(search_.random)}});
    return state;
  }

  void load_state(const nlohmann::json& state) override {
    load_saved_state("random_search", [&] {
      check_saved_state_header(state, "random_search", 1, settings_json());
      // Everything is read into `loaded` before it replaces the search, so a bad state leaves
      // this one intact.
      SearchRun loaded;
      loaded.box = saved_search_box(state, "random_search");
      loaded.best = exact_doubles(state.at("best"), "random_search best");
      if (loaded.best.size() != loaded.box.lower.size())
        throw Error("random_search: the saved box and best candidate do not fit together");
      loaded.random = saved_random(state);
      loaded.progress = saved_progress(state, "random_search");
      search_ = std::move(loaded);
    });
  }

 private:
  nlohmann::json settings_json() const { return {{"batch_size", batch_size_}}; }

  std::size_t batch_size_ = 30;
  SearchRun search_;
};

}  // namespace
}  // namespace gs::optimizers

GAINSCHED_EXPORT_OPTIMIZER(gs::optimizers::RandomSearch, "random_search", "1.0.0",
                           "uniform random search in the box, batch by batch")
