#include "gainsched/engine/loop/estimation_errors.hpp"

#include <algorithm>
#include <cmath>

#include "gainsched/error.hpp"

namespace gs {

void EstimationErrors::merge(const EstimationErrors& other) {
  if (sums_.empty())
    sums_.resize(other.sums_.size());
  if (other.sums_.size() != sums_.size())
    throw Error("estimation errors of estimators of different sizes cannot be merged");
  for (std::size_t v = 0; v < sums_.size(); ++v) {
    sums_[v].squares += other.sums_[v].squares;
    sums_[v].largest = std::max(sums_[v].largest, other.sums_[v].largest);
    sums_[v].count += other.sums_[v].count;
  }
}

nlohmann::json EstimationErrors::to_json(std::span<const std::string> names) const {
  nlohmann::json variables = nlohmann::json::object();
  for (std::size_t v = 0; v < sums_.size() && v < names.size(); ++v) {
    const Sum& s = sums_[v];
    if (s.count == 0)
      continue;
    variables[names[v]] = {{"rmse", std::sqrt(s.squares / static_cast<double>(s.count))},
                           {"max_error", s.largest}};
  }
  return variables;
}

nlohmann::json estimator_summary(const std::string& plugin, std::span<const std::string> names,
                                 const EstimationErrors& errors, nlohmann::json statistics) {
  return {{"estimator", plugin},
          {"estimated", std::vector<std::string>(names.begin(), names.end())},
          {"estimation_error", errors.to_json(names)},
          {"statistics", std::move(statistics)}};
}

}  // namespace gs
