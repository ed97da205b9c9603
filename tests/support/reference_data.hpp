#pragma once
// Reading the reference data (../shared/reference/cirl-cstr/*.csv) and comparing against it.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace gs::testing {

/// A CSV file with a header line, numbers only.
class ReferenceTable {
 public:
  explicit ReferenceTable(const std::string& relative_path) {
    const std::string file = std::string(GAINSCHED_REFERENCE_DIR) + "/" + relative_path;
    std::ifstream in(file);
    if (!in)
      throw std::runtime_error("cannot open reference file " + file);
    std::string line;
    bool header = true;
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r')
        line.pop_back();  // Windows line endings
      if (line.empty())
        continue;
      std::stringstream fields(line);
      std::string field;
      std::vector<double> row;
      while (std::getline(fields, field, ',')) {
        if (header) {
          columns_.push_back(field);
        } else {
          row.push_back(std::stod(field));
        }
      }
      if (!header) {
        if (row.size() != columns_.size())
          throw std::runtime_error("ragged row in " + file);
        rows_.push_back(std::move(row));
      }
      header = false;
    }
  }

  std::size_t rows() const { return rows_.size(); }
  std::size_t column(const std::string& name) const {
    auto it = std::find(columns_.begin(), columns_.end(), name);
    if (it == columns_.end())
      throw std::runtime_error("reference has no column " + name);
    return static_cast<std::size_t>(it - columns_.begin());
  }
  double at(std::size_t row, const std::string& name) const { return rows_[row][column(name)]; }

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> rows_;
};

/// |actual - expected| <= relative * |expected|, or <= absolute near zero.
inline ::testing::AssertionResult close_to_reference(double actual, double expected,
                                                     double relative = 1e-6,
                                                     double absolute = 1e-9) {
  const double error = std::abs(actual - expected);
  if (error <= std::max(relative * std::abs(expected), absolute)) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << actual << " differs from the reference " << expected << " by " << error << " (relative "
         << error / std::max(std::abs(expected), 1e-300) << ")";
}

}  // namespace gs::testing
