#include "gainsched/optimal_control/prescribed_inputs.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "gainsched/csv.hpp"
#include "gainsched/engine/io/regular_file.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/observation.hpp"
#include "gainsched/plant.hpp"

namespace gs {

InputSequence read_input_sequence(const std::filesystem::path& csv, const Plant& plant) {
  const std::string name = csv.string();
  // Its type and size checked before it is opened: a FIFO would block, /dev/zero never ends.
  const std::string text =
      read_regular_file(csv, "input sequence", limits::data_file_bytes, "limits::data_file_bytes");
  CsvReader reader(text, name);
  std::vector<std::string> header;
  if (!reader.next(header))
    throw ConfigError(fmt::format("{}: empty file, expected a header", name));
  const std::size_t header_line = reader.line();
  const auto column_of = [&](const std::string& column) -> std::ptrdiff_t {
    const auto at = std::find(header.begin(), header.end(), column);
    return at == header.end() ? -1 : at - header.begin();
  };
  const std::ptrdiff_t step_column = column_of("step");
  if (step_column < 0)
    throw ConfigError(fmt::format("{}:{}: the header has no 'step' column", name, header_line));
  const std::ptrdiff_t sub_column = column_of("sub_episode");
  std::vector<std::size_t> input_columns;
  for (const auto& input : plant.inputs()) {
    const std::ptrdiff_t c = column_of(input.name);
    if (c < 0) {
      throw ConfigError(fmt::format("{}:{}: the header has no column for input '{}'", name,
                                    header_line, input.name));
    }
    input_columns.push_back(static_cast<std::size_t>(c));
  }
  InputSequence sequence;
  sequence.input_count = plant.input_count();
  // Steps of the last sub-episode so far, counted apart from its values: the rows of an
  // input-free plant hold none.
  std::size_t steps = 0;
  std::size_t rows_read = 0;
  std::vector<std::string> fields;
  while (reader.next(fields)) {
    const std::size_t line = reader.line();
    if (fields.size() != header.size()) {
      throw ConfigError(fmt::format("{}:{}: {} fields, expected {} as the header has", name, line,
                                    fields.size(), header.size()));
    }
    if (++rows_read > limits::episode_steps) {
      throw ConfigError(fmt::format(
          "{}:{}: more than {} rows, the most steps a scenario may have (limits::episode_steps)",
          name, line, limits::episode_steps));
    }
    const auto number = [&](std::size_t column) {
      const auto value = parse_decimal(fields[column]);
      if (!value) {
        throw ConfigError(
            fmt::format("{}:{}: column '{}': '{}' is not a finite decimal number (expected "
                        "digits with an optional sign, point and exponent, e.g. -1.5e-3)",
                        name, line, header[column], fields[column]));
      }
      return *value;
    };
    const double sub = sub_column < 0 ? 0.0 : number(static_cast<std::size_t>(sub_column));
    const double step = number(static_cast<std::size_t>(step_column));
    if (sub < 0 || sub != std::floor(sub) ||
        sub > static_cast<double>(sequence.sub_episodes.size()) ||
        (sub + 1 < static_cast<double>(sequence.sub_episodes.size()))) {
      throw ConfigError(fmt::format(
          "{}:{}: sub_episode {} out of order (rows go by sub-episode, from 0)", name, line, sub));
    }
    if (static_cast<std::size_t>(sub) == sequence.sub_episodes.size()) {
      sequence.sub_episodes.emplace_back();
      steps = 0;
    }
    if (step != static_cast<double>(steps)) {
      throw ConfigError(
          fmt::format("{}:{}: step {} where step {} comes next", name, line, step, steps));
    }
    ++steps;
    auto& rows = sequence.sub_episodes.back();
    for (std::size_t c : input_columns)
      rows.push_back(number(c));
  }
  if (sequence.sub_episodes.empty())
    throw ConfigError(fmt::format("{}: no rows after the header", name));
  return sequence;
}

PrescribedInputs::PrescribedInputs(InputSequence sequence) : sequence_(std::move(sequence)) {
  if (sequence_.sub_episodes.empty())
    throw ConfigError("an input sequence needs at least one step");
  // An input-free plant's sequence holds no value (the "no controller" of docs/mpc.md).
  if (sequence_.input_count == 0)
    return;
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
  const std::size_t m = sequence_.input_count;
  if (m == 0)
    return;
  const auto& rows = sequence_.sub_episodes[std::min(observation.sub_episode_index(),
                                                     sequence_.sub_episodes.size() - 1)];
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
