#pragma once
// Order statistics over seeds.

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "loop/median.hpp"

namespace gs::detail {

struct Spread {
  double median = std::nan("");
  double mean = std::nan("");
  double min = std::nan("");
  double max = std::nan("");
};

inline Spread spread_of(std::vector<double> values) {
  std::erase_if(values, [](double v) { return std::isnan(v); });
  Spread s;
  if (values.empty())
    return s;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  s.median = median_of_sorted(values);
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(n);
  s.min = values.front();
  s.max = values.back();
  return s;
}

}  // namespace gs::detail
