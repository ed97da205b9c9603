#include "gainsched/engine/analysis/metrics.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "gainsched/csv.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/error.hpp"

namespace gs {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Rows [begin, end) of one sub-episode.
struct RowRange {
  std::size_t sub_episode = 0;
  std::size_t begin = 0;
  std::size_t end = 0;
};

std::vector<RowRange> sub_episode_ranges(const Trajectory& trajectory) {
  const std::size_t column = trajectory.column("sub_episode");
  std::vector<RowRange> ranges;
  for (std::size_t row = 0; row < trajectory.rows(); ++row) {
    const auto sub = static_cast<std::size_t>(trajectory.at(row, column));
    if (ranges.empty() || ranges.back().sub_episode != sub) {
      ranges.push_back({sub, row, row});
    }
    ranges.back().end = row + 1;
  }
  return ranges;
}

/// First time the normalised response p reaches `level`, interpolated; NaN if it never does.
double first_crossing(const std::vector<double>& p, const std::vector<double>& t, double level) {
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p[k] >= level) {
      if (k == 0)
        return t[0];
      const double s = (level - p[k - 1]) / (p[k] - p[k - 1]);
      return t[k - 1] + s * (t[k] - t[k - 1]);
    }
  }
  return kNaN;
}

/// The t_rel from which |e| stays within `band` (see the header).
double settling_time(const std::vector<double>& e, const std::vector<double>& t, double band) {
  std::size_t last_outside = e.size();
  for (std::size_t k = 0; k < e.size(); ++k) {
    if (std::abs(e[k]) > band)
      last_outside = k;
  }
  if (last_outside == e.size())
    return 0.0;
  if (last_outside + 1 == e.size())
    return kNaN;
  const std::size_t k = last_outside;
  // e[k] is outside on one side and e[k + 1] inside: |e| meets the band on that side between them.
  const double edge = e[k] > 0.0 ? band : -band;
  const double s = (e[k] - edge) / (e[k] - e[k + 1]);
  return t[k] + s * (t[k + 1] - t[k]);
}

StepMetrics segment_metrics(const std::string& name, std::size_t sub_episode,
                            std::size_t start_step, double start_time, double from, double to,
                            const std::vector<double>& y, const std::vector<double>& t_rel,
                            double dt, const MetricsOptions& options) {
  StepMetrics m;
  m.controlled = name;
  m.sub_episode = sub_episode;
  m.start_step = start_step;
  m.end_step = start_step + y.size();
  m.start_time = start_time;
  m.from = from;
  m.to = to;
  std::vector<double> e(y.size());
  for (std::size_t k = 0; k < y.size(); ++k) {
    e[k] = to - y[k];
    m.iae += std::abs(e[k]) * dt;
    m.ise += e[k] * e[k] * dt;
    m.itae += t_rel[k] * std::abs(e[k]) * dt;
  }
  m.final_error = e.back();
  const double step = to - from;  // NaN for the first segment
  const bool has_step = std::isfinite(step) && step != 0.0;
  const double band = options.settling_band * (has_step ? std::abs(step) : std::abs(to));
  m.settling_time = settling_time(e, t_rel, band);
  if (has_step) {
    const double direction = step > 0.0 ? 1.0 : -1.0;
    double beyond = 0.0;
    std::vector<double> p(y.size());
    for (std::size_t k = 0; k < y.size(); ++k) {
      beyond = std::max(beyond, (y[k] - to) * direction);
      p[k] = (y[k] - from) / step;
    }
    m.overshoot_percent = 100.0 * beyond / std::abs(step);
    const double t_low = first_crossing(p, t_rel, options.rise_low);
    const double t_high = first_crossing(p, t_rel, options.rise_high);
    m.rise_time = t_high - t_low;  // NaN when either is
  }
  return m;
}

std::string number(double value) {
  return std::isnan(value) ? std::string("nan") : fmt::format("{:.17g}", value);
}

std::string label_prefix(const CsvLabels& labels, bool header) {
  std::string s;
  for (const auto& [name, value] : labels)
    s += csv_field(header ? name : value) + ",";
  return s;
}

nlohmann::json nullable(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

}  // namespace

TrajectoryMetrics compute_metrics(const Trajectory& trajectory, const LoopSettings& loop,
                                  const std::vector<std::string>& input_names,
                                  const std::vector<std::vector<double>>& initial_controlled,
                                  const MetricsOptions& options) {
  TrajectoryMetrics metrics;
  const std::vector<RowRange> ranges = sub_episode_ranges(trajectory);
  const std::size_t time_column = trajectory.time_column();
  const std::size_t controlled = loop.controlled_names.size();
  std::vector<std::size_t> sp_columns, y_columns, u_columns;
  for (const auto& name : loop.controlled_names) {
    sp_columns.push_back(trajectory.column(name + "_sp"));
    y_columns.push_back(trajectory.column(name));
  }
  for (const auto& name : input_names)
    u_columns.push_back(trajectory.column(name));
  if (loop.initial_inputs.size() != input_names.size()) {
    throw Error(fmt::format("metrics: {} initial inputs for {} inputs", loop.initial_inputs.size(),
                            input_names.size()));
  }
  for (const auto& range : ranges) {
    if (range.sub_episode >= initial_controlled.size() ||
        initial_controlled[range.sub_episode].size() != controlled) {
      throw Error(
          fmt::format("metrics: no initial values of the {} controlled variables for "
                      "sub-episode {}",
                      controlled, range.sub_episode));
    }
  }

  for (std::size_t j = 0; j < controlled; ++j) {
    LoopTotals totals{loop.controlled_names[j], 0.0, 0.0};
    for (const auto& range : ranges) {
      // y_k = the state before step k: the previous row's state, or the initial state.
      const auto y_at = [&](std::size_t row) {
        return row == range.begin ? initial_controlled[range.sub_episode][j]
                                  : trajectory.at(row - 1, y_columns[j]);
      };
      std::size_t start = range.begin;
      double from = kNaN;
      while (start < range.end) {
        const double to = trajectory.at(start, sp_columns[j]);
        std::size_t end = start + 1;
        while (end < range.end && trajectory.at(end, sp_columns[j]) == to)
          ++end;
        const double start_time = trajectory.at(start, time_column);
        std::vector<double> y, t_rel;
        for (std::size_t row = start; row < end; ++row) {
          y.push_back(y_at(row));
          t_rel.push_back(trajectory.at(row, time_column) - start_time);
        }
        const std::size_t start_step = start - range.begin;
        StepMetrics m = segment_metrics(loop.controlled_names[j], range.sub_episode, start_step,
                                        start_time, from, to, y, t_rel, loop.dt, options);
        totals.iae += m.iae;
        totals.ise += m.ise;
        metrics.steps.push_back(std::move(m));
        from = to;
        start = end;
      }
    }
    metrics.loops.push_back(totals);
  }

  for (std::size_t i = 0; i < input_names.size(); ++i) {
    InputTotals totals{input_names[i], 0.0, {}};
    for (const auto& range : ranges) {
      double sub_total = 0.0;
      double segment = 0.0;
      double previous = loop.initial_inputs[i];
      std::size_t start = range.begin;
      for (std::size_t row = range.begin; row < range.end; ++row) {
        const double u = trajectory.at(row, u_columns[i]);
        segment += std::abs(u - previous);
        previous = u;
        // A segment ends before any setpoint changes, and at the end of the sub-episode.
        bool boundary = row + 1 == range.end;
        for (std::size_t j = 0; j < controlled && !boundary; ++j) {
          boundary = trajectory.at(row + 1, sp_columns[j]) != trajectory.at(row, sp_columns[j]);
        }
        if (boundary) {
          metrics.input_segments.push_back({input_names[i], range.sub_episode, start - range.begin,
                                            row + 1 - range.begin, segment});
          sub_total += segment;
          segment = 0.0;
          start = row + 1;
        }
      }
      totals.per_sub_episode.push_back(sub_total);
      totals.total_variation += sub_total;
    }
    metrics.inputs.push_back(std::move(totals));
  }
  return metrics;
}

TrajectoryMetrics compute_metrics(const Trajectory& trajectory, const LoopSettings& loop,
                                  const Plant& plant, const Scenario& scenario,
                                  const MetricsOptions& options) {
  std::vector<std::string> inputs;
  for (const auto& u : plant.inputs())
    inputs.push_back(u.name);
  std::vector<std::vector<double>> initial;
  for (const auto& sub : scenario.sub_episodes) {
    std::vector<double> values;
    for (const std::size_t state : loop.controlled_states)
      values.push_back(sub.initial_state.at(state));
    initial.push_back(std::move(values));
  }
  return compute_metrics(trajectory, loop, inputs, initial, options);
}

std::string step_metrics_csv(const TrajectoryMetrics& metrics, const CsvLabels& labels,
                             bool header) {
  std::string text;
  if (header) {
    text = label_prefix(labels, true) +
           "controlled,sub_episode,start_step,end_step,start_time,from,to,iae,ise,itae,"
           "overshoot_percent,rise_time,settling_time,final_error\n";
  }
  const std::string prefix = label_prefix(labels, false);
  for (const auto& m : metrics.steps) {
    text += fmt::format("{}{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", prefix,
                        csv_field(m.controlled), m.sub_episode, m.start_step, m.end_step,
                        number(m.start_time), number(m.from), number(m.to), number(m.iae),
                        number(m.ise), number(m.itae), number(m.overshoot_percent),
                        number(m.rise_time), number(m.settling_time), number(m.final_error));
  }
  return text;
}

std::string input_variation_csv(const TrajectoryMetrics& metrics, const CsvLabels& labels,
                                bool header) {
  std::string text;
  if (header)
    text = label_prefix(labels, true) + "input,sub_episode,start_step,end_step,total_variation\n";
  const std::string prefix = label_prefix(labels, false);
  for (const auto& v : metrics.input_segments) {
    text += fmt::format("{}{},{},{},{},{}\n", prefix, csv_field(v.input), v.sub_episode,
                        v.start_step, v.end_step, number(v.total_variation));
  }
  return text;
}

void write_metrics_csv(const TrajectoryMetrics& metrics, const std::filesystem::path& directory) {
  write_file_atomically(directory / "step_metrics.csv", step_metrics_csv(metrics));
  write_file_atomically(directory / "input_variation.csv", input_variation_csv(metrics));
}

nlohmann::json to_json(const TrajectoryMetrics& metrics) {
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& m : metrics.steps) {
    steps.push_back({{"controlled", m.controlled},
                     {"sub_episode", m.sub_episode},
                     {"start_step", m.start_step},
                     {"end_step", m.end_step},
                     {"start_time", m.start_time},
                     {"from", nullable(m.from)},
                     {"to", m.to},
                     {"iae", m.iae},
                     {"ise", m.ise},
                     {"itae", m.itae},
                     {"overshoot_percent", nullable(m.overshoot_percent)},
                     {"rise_time", nullable(m.rise_time)},
                     {"settling_time", nullable(m.settling_time)},
                     {"final_error", m.final_error}});
  }
  nlohmann::json segments = nlohmann::json::array();
  for (const auto& v : metrics.input_segments) {
    segments.push_back({{"input", v.input},
                        {"sub_episode", v.sub_episode},
                        {"start_step", v.start_step},
                        {"end_step", v.end_step},
                        {"total_variation", v.total_variation}});
  }
  nlohmann::json loops = nlohmann::json::array();
  for (const auto& l : metrics.loops) {
    loops.push_back({{"controlled", l.controlled}, {"iae", l.iae}, {"ise", l.ise}});
  }
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& i : metrics.inputs) {
    inputs.push_back({{"input", i.input},
                      {"total_variation", i.total_variation},
                      {"per_sub_episode", i.per_sub_episode}});
  }
  return {{"steps", steps}, {"input_segments", segments}, {"loops", loops}, {"inputs", inputs}};
}

}  // namespace gs
