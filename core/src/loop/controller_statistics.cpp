#include "gainsched/engine/loop/controller_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs {

void merge_statistics(nlohmann::json& total, const nlohmann::json& more) {
  if (total.is_null())
    total = nlohmann::json::object();
  for (const auto& [key, value] : more.items()) {
    if (!total.contains(key)) {
      total[key] = value;
      continue;
    }
    nlohmann::json& sum = total[key];
    if (value.is_array() && sum.is_array()) {
      sum.insert(sum.end(), value.begin(), value.end());
    } else if (value.is_number_unsigned() && sum.is_number_unsigned()) {
      sum = sum.get<std::uint64_t>() + value.get<std::uint64_t>();
    } else if (value.is_number() && sum.is_number()) {
      sum = sum.get<double>() + value.get<double>();
    } else if (value.is_string() && sum.is_string()) {
      // A label (nmpc's model_integrator): the same in every rollout, or each one listed once.
      const std::string label = value.get<std::string>();
      const std::string labels = sum.get<std::string>();
      bool listed = false;
      for (std::size_t start = 0; start <= labels.size();) {
        const std::size_t end = std::min(labels.find(", ", start), labels.size());
        listed = listed || labels.compare(start, end - start, label) == 0;
        start = end + 2;
      }
      if (!listed)
        sum = labels + ", " + label;
    } else {
      throw Error(fmt::format("controller statistics '{}': cannot merge {} into {}", key,
                              value.type_name(), sum.type_name()));
    }
  }
}

double nearest_rank_quantile(std::span<const double> sorted, double q) {
  if (sorted.empty())
    return 0.0;
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

nlohmann::json summarize_statistics(const nlohmann::json& statistics) {
  nlohmann::json summary = nlohmann::json::object();
  for (const auto& [key, value] : statistics.items()) {
    if (!value.is_array()) {
      summary[key] = value;
      continue;
    }
    std::vector<double> sorted = value.get<std::vector<double>>();
    std::sort(sorted.begin(), sorted.end());
    summary[key] = {{"median", nearest_rank_quantile(sorted, 0.5)},
                    {"p95", nearest_rank_quantile(sorted, 0.95)},
                    {"max", nearest_rank_quantile(sorted, 1.0)}};
  }
  return summary;
}

}  // namespace gs
