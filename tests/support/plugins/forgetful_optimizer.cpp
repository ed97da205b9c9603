// An optimizer that cannot save its state (Optimizer's default save_state and load_state): a
// training with checkpoints asked for must warn once and run without them.
#include <algorithm>
#include <limits>

#include "gainsched/config.hpp"
#include "gainsched/optimizer.hpp"
#include "gainsched/plugin.hpp"
#include "gainsched/random.hpp"

namespace {

class ForgetfulOptimizer final : public gs::Optimizer {
 public:
  explicit ForgetfulOptimizer(const gs::OptimizerArgs&) : random_(0) {}
  void start(const gs::SearchBox& box, std::uint64_t seed, std::size_t budget) override {
    box_ = box;
    random_.reseed(seed);
    budget_ = budget;
    evaluations_ = 0;
    best_ = box.lower;
    best_cost_ = std::numeric_limits<double>::infinity();
  }
  bool finished() const override { return evaluations_ >= budget_; }
  std::vector<gs::Candidate> ask() override {
    std::vector<gs::Candidate> batch(std::min<std::size_t>(7, budget_ - evaluations_));
    for (auto& x : batch) {
      for (std::size_t i = 0; i < box_.lower.size(); ++i)
        x.push_back(random_.uniform(box_.lower[i], box_.upper[i]));
    }
    return batch;
  }
  void tell(std::span<const gs::Candidate> candidates, std::span<const double> costs) override {
    for (std::size_t i = 0; i < costs.size(); ++i) {
      if (costs[i] < best_cost_) {
        best_cost_ = costs[i];
        best_ = candidates[i];
      }
    }
    evaluations_ += costs.size();
  }
  const gs::Candidate& best_candidate() const override { return best_; }
  double best_cost() const override { return best_cost_; }
  std::size_t evaluations() const override { return evaluations_; }

 private:
  gs::SearchBox box_;
  gs::Random random_;
  std::size_t budget_ = 0;
  std::size_t evaluations_ = 0;
  gs::Candidate best_;
  double best_cost_ = 0.0;
};

}  // namespace

GAINSCHED_EXPORT_OPTIMIZER(ForgetfulOptimizer, "forgetful", "0.0.1",
                           "random search that cannot save its state")
