#pragma once
// A recorded episode: one row per control step, columns named after the plant's variables.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace gs {

/// The header of a trajectory's time column for a plant whose time unit is `unit`: "time [min]".
std::string time_column_name(std::string_view unit);

class Plant;

/// The columns of a recorded closed loop: sub_episode, step, time, a setpoint per controlled
/// state (`<name>_sp`), the inputs, states and disturbances, the controller's signals, cost.
std::vector<std::string> closed_loop_columns(const Plant& plant,
                                             const std::vector<std::string>& controlled_names,
                                             const std::vector<std::string>& signal_names);

class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(std::vector<std::string> columns) : columns_(std::move(columns)) {}
  /// A trajectory of `values`, row after row; gs::Error unless they fill whole rows.
  Trajectory(std::vector<std::string> columns, std::vector<double> values);

  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t column(const std::string& name) const;  ///< throws gs::Error when absent
  /// The time column: "time [<unit>]" (time_column_name), or "time" as written before plants
  /// declared a time unit; throws gs::Error when there is neither.
  std::size_t time_column() const;
  std::size_t rows() const { return columns_.empty() ? 0 : values_.size() / columns_.size(); }
  /// Every value, row after row.
  const std::vector<double>& values() const { return values_; }
  double at(std::size_t row, std::size_t column) const {
    return values_[row * columns_.size() + column];
  }

  /// Appends a row; `row` has one value per column.
  void append(const std::vector<double>& row);
  void reserve_rows(std::size_t rows) { values_.reserve(rows * columns_.size()); }

  /// Writes CSV (RFC 4180, csv.hpp) with a header line, every number with 17 significant digits,
  /// atomically.
  void write_csv(const std::filesystem::path& file) const;

 private:
  std::vector<std::string> columns_;
  std::vector<double> values_;
};

}  // namespace gs
