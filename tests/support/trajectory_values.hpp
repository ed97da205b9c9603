#pragma once
// A recorded trajectory's column as numbers, and their comparison with closed-form values: what
// the loop tests that do a plant by hand compare.

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gainsched/engine/loop/trajectory.hpp"

namespace gs::testing {

/// Column `name` of `record`, rows [from, from + count) (count: to the end by default).
inline std::vector<double> column_values(
    const Trajectory& record, const std::string& name, std::size_t from = 0,
    std::size_t count = std::numeric_limits<std::size_t>::max()) {
  std::vector<double> values;
  const std::size_t end = count > record.rows() - from ? record.rows() : from + count;
  for (std::size_t row = from; row < end; ++row)
    values.push_back(record.at(row, record.column(name)));
  return values;
}

/// Each of `actual` within 1e-9 of `expected`.
inline void expect_near_values(const std::vector<double>& actual,
                               const std::vector<double>& expected) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t i = 0; i < actual.size(); ++i)
    EXPECT_NEAR(actual[i], expected[i], 1e-9) << "row " << i;
}

}  // namespace gs::testing
