// Random search that breaks one rule of the optimizer contract, chosen by `fault`: the trainer
// must refuse what it hands back with a PluginFailure naming it.
//   none           keeps every rule
//   best_empty     best_candidate() is empty
//   ask_outside    asks for a candidate outside the box
//   ask_nan        asks for a NaN
//   ask_empty      asks for nothing although not finished
//   ask_wrong_size asks for candidates with one value too many
//   never_finish   finished() is never true
//   miscount       evaluations() counts one evaluation too few
//   throw_int      tell() throws an int
//   show_budget    start() throws, saying the budget it was given
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "gainsched/config.hpp"
#include "gainsched/plugin.hpp"
#include "gainsched/random.hpp"

namespace {

class MisbehavingOptimizer final : public gs::Optimizer {
 public:
  explicit MisbehavingOptimizer(const gs::OptimizerArgs& args)
      : fault_(args.settings.get_string("fault", "none")) {
    args.settings.allow_only({"fault"});
  }
  void start(const gs::SearchBox& box, std::uint64_t seed, std::size_t budget) override {
    gs::check_search_box(box, "misbehaving");
    if (fault_ == "show_budget")
      throw std::runtime_error("started with a budget of " + std::to_string(budget) +
                               " evaluations");
    box_ = box;
    random_.reseed(seed);
    budget_ = budget;
    evaluations_ = 0;
    best_ = box.lower;
  }
  bool finished() const override { return fault_ != "never_finish" && evaluations_ >= budget_; }
  std::vector<gs::Candidate> ask() override {
    if (fault_ == "ask_empty")
      return {};
    const std::size_t left = budget_ > evaluations_ ? budget_ - evaluations_ : 0;
    std::vector<gs::Candidate> batch(fault_ == "never_finish" ? 5 : std::min<std::size_t>(5, left),
                                     gs::Candidate(box_.dimension()));
    for (auto& x : batch) {
      for (std::size_t i = 0; i < x.size(); ++i)
        x[i] = random_.uniform(box_.lower[i], box_.upper[i]);
    }
    if (fault_ == "ask_outside")
      batch.back()[0] = box_.upper[0] + 1000.0;
    if (fault_ == "ask_nan")
      batch.front()[0] = std::nan("");
    if (fault_ == "ask_wrong_size")
      batch.front().push_back(1.0);
    return batch;
  }
  void tell(std::span<const gs::Candidate> candidates, std::span<const double> costs) override {
    if (fault_ == "throw_int")
      throw 42;
    for (std::size_t i = 0; i < costs.size(); ++i) {
      if (costs[i] < best_cost_) {
        best_cost_ = costs[i];
        best_ = candidates[i];
      }
    }
    evaluations_ += costs.size() - (fault_ == "miscount" ? 1 : 0);
  }
  const gs::Candidate& best_candidate() const override {
    static const gs::Candidate empty;
    return fault_ == "best_empty" ? empty : best_;
  }
  double best_cost() const override { return best_cost_; }
  std::size_t evaluations() const override { return evaluations_; }

 private:
  std::string fault_;
  gs::SearchBox box_;
  gs::Random random_{0};
  std::size_t budget_ = 0;
  std::size_t evaluations_ = 0;
  gs::Candidate best_;
  double best_cost_ = std::numeric_limits<double>::infinity();
};

}  // namespace

GAINSCHED_EXPORT_OPTIMIZER(MisbehavingOptimizer, "misbehaving", "0.0.1",
                           "random search that breaks the rule its settings name")
