#include "gainsched/engine/analysis/estimation_replay.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/csv.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/regular_file.hpp"
#include "gainsched/engine/loop/estimation_errors.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/plugin_loader.hpp"
#include "gainsched/random.hpp"

namespace gs {

Trajectory read_trajectory_csv(const std::filesystem::path& file) {
  const std::string text =
      read_regular_file(file, "trajectory", limits::data_file_bytes, "limits::data_file_bytes");
  CsvReader reader(text, file.string());
  std::vector<std::string> fields;
  if (!reader.next(fields))
    throw ConfigError(fmt::format("{}: the file is empty (expected a header line)", file.string()));
  const std::vector<std::string> columns = fields;
  std::vector<double> values;
  while (reader.next(fields)) {
    if (fields.size() != columns.size()) {
      throw ConfigError(fmt::format("{}:{}: {} fields, the header has {}", file.string(),
                                    reader.line(), fields.size(), columns.size()));
    }
    for (std::size_t c = 0; c < fields.size(); ++c) {
      const std::optional<double> value = parse_decimal(fields[c]);
      if (!value) {
        throw ConfigError(fmt::format("{}:{}: column '{}' holds '{}', expected a number",
                                      file.string(), reader.line(), columns[c], fields[c]));
      }
      values.push_back(*value);
    }
  }
  return Trajectory(columns, std::move(values));
}

MeasurementModel measurement_model(const Experiment& experiment,
                                   const std::vector<std::string>& names,
                                   const std::vector<double>& stds) {
  const Plant& plant = experiment.plant();
  const MeasurementModel every = measure_every_state(plant, experiment.loop().noise);
  if (names.empty()) {
    if (!stds.empty())
      throw ConfigError("a sensor noise needs the list of measured states it belongs to");
    return every;
  }
  if (!stds.empty() && stds.size() != names.size()) {
    throw ConfigError(fmt::format("{} measured state(s) but {} sensor noise value(s)", names.size(),
                                  stds.size()));
  }
  MeasurementModel model;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::size_t state = plant.state_index(names[i]);
    model.states.push_back(state);
    const double std = stds.empty() ? every.noise_std[state] : stds[i];
    if (!(std::isfinite(std) && std >= 0.0)) {
      throw ConfigError(
          fmt::format("the sensor noise of {} is {}, expected a finite standard "
                      "deviation >= 0",
                      names[i], std));
    }
    model.noise_std.push_back(std);
  }
  return model;
}

namespace {

std::optional<std::size_t> optional_column(const Trajectory& t, const std::string& name) {
  const auto& c = t.columns();
  const auto it = std::find(c.begin(), c.end(), name);
  if (it == c.end())
    return std::nullopt;
  return static_cast<std::size_t>(it - c.begin());
}

std::size_t required_column(const Trajectory& t, const std::string& name) {
  const auto c = optional_column(t, name);
  if (!c) {
    throw ConfigError(fmt::format("the trajectory has no column '{}' (its columns: {})", name,
                                  fmt::join(t.columns(), ", ")));
  }
  return *c;
}

}  // namespace

EstimationReplay replay_estimator(const Experiment& experiment, const Trajectory& recorded,
                                  const EstimationRequest& request) {
  const Plant& plant = experiment.plant();
  const LoopSettings& loop = experiment.loop();
  const std::string scenario_name =
      request.scenario.empty() ? experiment.simulate_defaults().scenario : request.scenario;
  const Scenario& scenario = experiment.scenario(scenario_name);
  const MeasurementModel& measured = request.measurements;
  auto estimator = experiment.loader().create_estimator(
      request.estimator, EstimatorArgs{request.settings, plant, experiment.control_loop(), measured,
                                       &loop, &experiment.integrator()});
  const auto& names = estimator->variable_names();
  const std::size_t n = plant.state_count();

  const std::size_t sub_column = required_column(recorded, "sub_episode");
  const std::size_t time_column = recorded.time_column();
  std::vector<std::size_t> input_columns, state_columns;
  for (const auto& u : plant.inputs())
    input_columns.push_back(required_column(recorded, u.name));
  for (const auto& x : plant.states())
    state_columns.push_back(required_column(recorded, x.name));
  std::vector<std::optional<std::size_t>> measured_columns;
  for (std::size_t i : measured.states)
    measured_columns.push_back(optional_column(recorded, plant.states()[i].name + "_meas"));
  // The true value of each estimated variable: a state's or disturbance's column, a parameter's
  // value, nothing for an output bias.
  std::vector<std::optional<std::size_t>> truth_columns(names.size());
  std::vector<std::optional<double>> truth_values(names.size());
  for (std::size_t v = 0; v < names.size(); ++v) {
    if (v < n) {
      truth_columns[v] = state_columns[v];
      continue;
    }
    truth_columns[v] = optional_column(recorded, names[v]);
    const auto& p = plant.parameters();
    const auto it =
        std::find_if(p.begin(), p.end(), [&](const auto& i) { return i.name == names[v]; });
    if (!truth_columns[v] && it != p.end())
      truth_values[v] = loop.parameters[static_cast<std::size_t>(it - p.begin())];
  }

  // A loop that ran an estimator recorded its `<name>_hat` columns: that estimator's, not this
  // one's. This replay's take their place (where the first of them was), so that the file holds
  // one estimate of each name and the loop's own estimator replayed gives the recorded file back.
  // Appending beside them would leave two `x_hat` columns, the first of which a reader by name
  // finds; refusing would make a recorded run unreplayable, though its `_meas` columns are the
  // very measurements to replay.
  const auto read_by_the_replay = [&](const std::string& column) {
    const auto named = [&](const auto& infos) {
      return std::any_of(infos.begin(), infos.end(),
                         [&](const auto& info) { return info.name == column; });
    };
    return named(plant.states()) || named(plant.inputs()) || named(plant.disturbances());
  };
  std::vector<std::size_t> kept;  // the recorded columns written out, in their order
  std::size_t hat_at = recorded.columns().size();  // where in `kept` this replay's columns go
  std::vector<std::string> replaced;
  for (std::size_t c = 0; c < recorded.columns().size(); ++c) {
    const std::string& column = recorded.columns()[c];
    if (column.ends_with("_hat") && !read_by_the_replay(column)) {
      hat_at = std::min(hat_at, kept.size());
      replaced.push_back(column);
    } else {
      kept.push_back(c);
    }
  }
  hat_at = std::min(hat_at, kept.size());
  std::vector<std::string> columns;
  for (std::size_t k = 0; k <= kept.size(); ++k) {
    if (k == hat_at) {
      for (const auto& name : names)
        columns.push_back(name + "_hat");
    }
    if (k < kept.size())
      columns.push_back(recorded.columns()[kept[k]]);
  }
  Trajectory out(columns);
  out.reserve_rows(recorded.rows());
  EstimationErrors errors(names.size());
  std::vector<double> y(measured.size()), u(plant.input_count()), row;
  Random noise(derive_seed(request.seed, {0x65737469}));
  // y_k: the row's `<state>_meas` column where it has a number (what the loop's sensors gave at
  // the row's step), else the true x_k plus seeded sensor noise.
  const auto measure = [&](std::span<const double> x, std::size_t r) {
    for (std::size_t j = 0; j < measured.size(); ++j) {
      const double recorded_value =
          measured_columns[j] ? recorded.at(r, *measured_columns[j]) : std::nan("");
      y[j] = std::isnan(recorded_value)
                 ? x[measured.states[j]] + measured.noise_std[j] * noise.normal()
                 : recorded_value;
    }
  };
  std::vector<double> x(n);  // the true x_k of the row's step
  const std::vector<double> initial_inputs =
      loop.initial_inputs.empty() ? plant.nominal_inputs() : loop.initial_inputs;
  double sub_episode = -1.0;
  std::size_t first_row = 0;
  for (std::size_t r = 0; r < recorded.rows(); ++r) {
    if (recorded.at(r, sub_column) != sub_episode) {
      sub_episode = recorded.at(r, sub_column);
      first_row = r;
      const auto index = static_cast<std::size_t>(sub_episode);
      if (!(sub_episode >= 0.0) || index >= scenario.sub_episodes.size()) {
        throw ConfigError(fmt::format(
            "row {} of the trajectory is in sub-episode {}, scenario '{}' has {} sub-episode(s)",
            r + 1, sub_episode, scenario_name, scenario.sub_episodes.size()));
      }
      const auto& written = scenario.sub_episodes[index].initial_state;
      x = written.empty() ? loop.initial_state : written;
      estimator->reset(x, derive_seed(request.seed, {index}));
    } else {
      // Over the previous row's interval, with the inputs the plant integrated there: u_{k-1}, or
      // u_{k-1-delay} under a dead time (loop.input_delay), the initial inputs before the first.
      const std::size_t previous = r - 1;
      for (std::size_t i = 0; i < u.size(); ++i) {
        const std::size_t delay = i < loop.input_delay.size() ? loop.input_delay[i] : 0;
        u[i] = previous >= first_row + delay ? recorded.at(previous - delay, input_columns[i])
                                             : initial_inputs[i];
      }
      estimator->predict(recorded.at(previous, time_column), u);
    }
    measure(x, r);
    estimator->update(y);
    const auto z = estimator->estimate();
    row.clear();
    for (std::size_t k = 0; k <= kept.size(); ++k) {
      if (k == hat_at)
        row.insert(row.end(), z.begin(), z.end());
      if (k < kept.size())
        row.push_back(recorded.at(r, kept[k]));
    }
    out.append(row);
    for (std::size_t v = 0; v < names.size(); ++v) {
      if (v < n)
        errors.add(v, z[v] - x[v]);
      else if (truth_columns[v])
        errors.add(v, z[v] - recorded.at(r, *truth_columns[v]));
      else if (truth_values[v])
        errors.add(v, z[v] - *truth_values[v]);
    }
    for (std::size_t i = 0; i < n; ++i)
      x[i] = recorded.at(r, state_columns[i]);  // x_{k+1}, the next row's x_k
  }

  std::vector<std::string> measured_names;
  for (std::size_t i : measured.states)
    measured_names.push_back(plant.states()[i].name);
  nlohmann::json summary =
      estimator_summary(estimator.plugin_name(), names, errors, estimator->statistics());
  summary["scenario"] = scenario_name;
  summary["measured"] = measured_names;
  summary["sensor_noise_std"] = measured.noise_std;
  summary["seed"] = request.seed;
  summary["rows"] = recorded.rows();
  // Only for a trajectory that had estimates: every other replay's summary stays as it was.
  if (!replaced.empty())
    summary["replaced_columns"] = replaced;
  return {std::move(out), std::move(summary)};
}

}  // namespace gs
