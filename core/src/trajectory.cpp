#include "gainsched/trajectory.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "gainsched/atomic_file.hpp"
#include "gainsched/error.hpp"

namespace gs {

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
  std::string text;
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    if (c > 0)
      text += ',';
    text += columns_[c];
  }
  text += '\n';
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
