#pragma once
// The median of a sample: of the rollouts' violation metrics here, of the seeds' results in a
// study (study/statistics.hpp). One definition, so that both summaries agree.

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

namespace gs::detail {

/// The median of `sorted` (ascending): its middle value, the mean of the middle two of an even
/// count. NaN of none.
inline double median_of_sorted(std::span<const double> sorted) {
  const std::size_t n = sorted.size();
  if (n == 0)
    return std::nan("");
  return n % 2 == 1 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
}

/// The median of `values`, in any order.
inline double median_of(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return median_of_sorted(values);
}

}  // namespace gs::detail
