#include "gainsched/optimal_control/prescribed_inputs.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/format.h>

#include "gainsched/error.hpp"
#include "gainsched/observation.hpp"
#include "gainsched/plant.hpp"

namespace gs {

namespace {

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) {
    if (!field.empty() && field.back() == '\r')
      field.pop_back();
    if (field.size() >= 2 && field.front() == '"' && field.back() == '"')
      field = field.substr(1, field.size() - 2);
    fields.push_back(field);
  }
  if (!line.empty() && line.back() == ',')
    fields.emplace_back();
  return fields;
}

}  // namespace

InputSequence read_input_sequence(const std::filesystem::path& csv, const Plant& plant) {
  std::ifstream in(csv);
  if (!in)
    throw ConfigError(fmt::format("{}: cannot open the input sequence", csv.string()));
  std::string line;
  if (!std::getline(in, line))
    throw ConfigError(fmt::format("{}: empty file, expected a header", csv.string()));
  const auto header = split_fields(line);
  const auto column_of = [&](const std::string& name) -> std::ptrdiff_t {
    const auto at = std::find(header.begin(), header.end(), name);
    return at == header.end() ? -1 : at - header.begin();
  };
  const std::ptrdiff_t step_column = column_of("step");
  if (step_column < 0)
    throw ConfigError(fmt::format("{}:1: the header has no 'step' column", csv.string()));
  const std::ptrdiff_t sub_column = column_of("sub_episode");
  std::vector<std::size_t> input_columns;
  for (const auto& input : plant.inputs()) {
    const std::ptrdiff_t c = column_of(input.name);
    if (c < 0) {
      throw ConfigError(
          fmt::format("{}:1: the header has no column for input '{}'", csv.string(), input.name));
    }
    input_columns.push_back(static_cast<std::size_t>(c));
  }
  InputSequence sequence;
  sequence.input_count = plant.input_count();
  std::size_t line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line == "\r")
      continue;
    const auto fields = split_fields(line);
    const auto number = [&](std::size_t column) {
      if (column >= fields.size()) {
        throw ConfigError(fmt::format("{}:{}: {} fields, expected {} as the header has",
                                      csv.string(), line_number, fields.size(), header.size()));
      }
      char* end = nullptr;
      const double value = std::strtod(fields[column].c_str(), &end);
      if (fields[column].empty() || *end != '\0') {
        throw ConfigError(fmt::format("{}:{}: column '{}': '{}' is not a number", csv.string(),
                                      line_number, header[column], fields[column]));
      }
      return value;
    };
    const double sub = sub_column < 0 ? 0.0 : number(static_cast<std::size_t>(sub_column));
    const double step = number(static_cast<std::size_t>(step_column));
    if (sub < 0 || sub != std::floor(sub) ||
        sub > static_cast<double>(sequence.sub_episodes.size()) ||
        (sub + 1 < static_cast<double>(sequence.sub_episodes.size()))) {
      throw ConfigError(
          fmt::format("{}:{}: sub_episode {} out of order (rows go by sub-episode, "
                      "from 0)",
                      csv.string(), line_number, sub));
    }
    if (static_cast<std::size_t>(sub) == sequence.sub_episodes.size())
      sequence.sub_episodes.emplace_back();
    auto& rows = sequence.sub_episodes.back();
    const std::size_t expected = rows.size() / sequence.input_count;
    if (step != static_cast<double>(expected)) {
      throw ConfigError(fmt::format("{}:{}: step {} where step {} comes next", csv.string(),
                                    line_number, step, expected));
    }
    for (std::size_t c : input_columns)
      rows.push_back(number(c));
  }
  if (sequence.sub_episodes.empty())
    throw ConfigError(fmt::format("{}: no rows after the header", csv.string()));
  return sequence;
}

PrescribedInputs::PrescribedInputs(InputSequence sequence) : sequence_(std::move(sequence)) {
  if (sequence_.input_count == 0 || sequence_.sub_episodes.empty())
    throw ConfigError("an input sequence needs at least one input and one step");
  for (const auto& rows : sequence_.sub_episodes) {
    if (rows.empty() || rows.size() % sequence_.input_count != 0) {
      throw ConfigError(fmt::format("an input sequence of {} inputs has a sub-episode of {} values",
                                    sequence_.input_count, rows.size()));
    }
  }
}

std::unique_ptr<Controller> PrescribedInputs::clone() const {
  return std::make_unique<PrescribedInputs>(*this);
}

void PrescribedInputs::compute(const Observation& observation, std::span<double> inputs) {
  const auto& rows = sequence_.sub_episodes[std::min(observation.sub_episode_index(),
                                                     sequence_.sub_episodes.size() - 1)];
  const std::size_t m = sequence_.input_count;
  const std::size_t step = std::min(observation.step(), rows.size() / m - 1);
  std::copy(rows.begin() + static_cast<std::ptrdiff_t>(step * m),
            rows.begin() + static_cast<std::ptrdiff_t>((step + 1) * m), inputs.begin());
}

void PrescribedInputs::set_parameters(std::span<const double> values) {
  if (!values.empty())
    throw ConfigError(
        fmt::format("an input sequence has no tunable parameters, got {}", values.size()));
}

}  // namespace gs
