#include "gainsched/engine/loop/trajectory.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "gainsched/csv.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/error.hpp"
#include "gainsched/plant.hpp"

namespace gs {

std::vector<std::string> closed_loop_columns(const Plant& plant,
                                             const std::vector<std::string>& controlled_names,
                                             const std::vector<std::string>& signal_names) {
  std::vector<std::string> columns{"sub_episode", "step", time_column_name(plant.time_unit())};
  for (const auto& name : controlled_names)
    columns.push_back(name + "_sp");
  for (const auto& u : plant.inputs())
    columns.push_back(u.name);
  for (const auto& x : plant.states())
    columns.push_back(x.name);
  for (const auto& d : plant.disturbances())
    columns.push_back(d.name);
  columns.insert(columns.end(), signal_names.begin(), signal_names.end());
  columns.push_back("cost");
  return columns;
}

std::size_t Trajectory::column(const std::string& name) const {
  auto it = std::find(columns_.begin(), columns_.end(), name);
  if (it == columns_.end())
    throw Error(fmt::format("trajectory has no column '{}'", name));
  return static_cast<std::size_t>(it - columns_.begin());
}

std::string time_column_name(std::string_view unit) {
  return fmt::format("time [{}]", unit);
}

std::size_t Trajectory::time_column() const {
  const auto it = std::find_if(columns_.begin(), columns_.end(), [](const std::string& name) {
    return name == "time" || (name.starts_with("time [") && name.ends_with(']'));
  });
  if (it == columns_.end())
    throw Error("trajectory has no time column ('time [<unit>]')");
  return static_cast<std::size_t>(it - columns_.begin());
}

Trajectory::Trajectory(std::vector<std::string> columns, std::vector<double> values)
    : columns_(std::move(columns)), values_(std::move(values)) {
  if (columns_.empty() ? !values_.empty() : values_.size() % columns_.size() != 0) {
    throw Error(fmt::format("a trajectory of {} values cannot fill rows of {} columns",
                            values_.size(), columns_.size()));
  }
}

void Trajectory::append(const std::vector<double>& row) {
  if (row.size() != columns_.size()) {
    throw Error(
        fmt::format("trajectory row has {} values for {} columns", row.size(), columns_.size()));
  }
  values_.insert(values_.end(), row.begin(), row.end());
}

void Trajectory::write_csv(const std::filesystem::path& file) const {
  std::string text = csv_row(columns_);
  for (std::size_t r = 0; r < rows(); ++r) {
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      if (c > 0)
        text += ',';
      text += fmt::format("{:.17g}", at(r, c));
    }
    text += '\n';
  }
  write_file_atomically(file, text);
}

}  // namespace gs
