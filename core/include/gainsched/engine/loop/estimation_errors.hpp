#pragma once
// The estimation-error summary of an estimator: per estimated variable, the RMSE and the largest
// absolute error against its true value, over the steps it was compared at. One summary for the
// closed loop's estimator (simulate, evaluate, run) and for `gainsched analyze estimate`.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gs {

class EstimationErrors {
 public:
  EstimationErrors() = default;
  explicit EstimationErrors(std::size_t variables) : sums_(variables) {}

  /// Zero sums for `variables` variables (allocating only when the count changes).
  void clear(std::size_t variables) {
    sums_.resize(variables);
    std::fill(sums_.begin(), sums_.end(), Sum{});
  }
  /// One error (estimate - truth) of variable `v`. Never allocates.
  void add(std::size_t v, double error) {
    Sum& s = sums_[v];
    s.squares += error * error;
    s.largest = std::max(s.largest, std::abs(error));
    ++s.count;
  }
  /// The errors of `other` after these, variable by variable (the rollouts of a study in order).
  void merge(const EstimationErrors& other);
  std::size_t size() const { return sums_.size(); }

  /// {name: {"rmse", "max_error"}} for each variable compared at least once (a variable without
  /// a truth, an output bias, is left out).
  nlohmann::json to_json(std::span<const std::string> names) const;

 private:
  struct Sum {
    double squares = 0.0;
    double largest = 0.0;
    std::size_t count = 0;
  };
  std::vector<Sum> sums_;
};

/// What a summary reports of an estimator: {"estimator": its plugin, "estimated": `names`,
/// "estimation_error": errors.to_json(names), "statistics": its Estimator::statistics()}.
nlohmann::json estimator_summary(const std::string& plugin, std::span<const std::string> names,
                                 const EstimationErrors& errors, nlohmann::json statistics);

}  // namespace gs
