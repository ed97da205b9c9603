#pragma once
// An optimizer minimises a cost over a box through ask/tell: ask() proposes candidates, the
// engine evaluates them (in parallel, wherever it likes), tell() hands back their costs.
// The optimizer never calls the cost itself, which is what lets evaluation be distributed.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace gs {

class ConfigNode;

/// What an optimizer plugin's constructor receives.
struct OptimizerArgs {
  const ConfigNode& settings;  ///< the optimizer's `settings:` section (may be empty)
};

struct SearchBox {
  std::vector<double> lower;
  std::vector<double> upper;
  std::size_t dimension() const { return lower.size(); }
};

using Candidate = std::vector<double>;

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

 protected:
  Optimizer() = default;
};

}  // namespace gs
