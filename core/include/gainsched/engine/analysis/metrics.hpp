#pragma once
// Control metrics of a recorded closed-loop trajectory: per loop and per setpoint step, the
// integral errors (IAE, ISE, ITAE), overshoot, rise time and settling time; per input, its total
// variation.
//
// Which samples are used. Row k of a trajectory (see ClosedLoop::trajectory_columns()) holds the
// setpoint r_k in force at step k, the input u_k applied over step k and the state AFTER step k.
// The error of step k is the one the cost uses: e_k = r_k - y_k, where y_k is the state BEFORE
// step k, i.e. the state column of row k - 1 of the same sub-episode, and, for k = 0, the
// sub-episode's initial state. So y_k is the true state at time t_k (the row's `time`), and a
// segment's first sample is the state just before its new setpoint takes effect. The state after
// the last step of a sub-episode is not used, exactly as the cost does not use it.
//
// Segments. Per controlled variable and sub-episode, a segment runs from one change of that
// variable's setpoint to the next (the first one from step 0): steps [start_step, end_step).
// `from` is the setpoint before the change and `to` the one in force; the first segment of a
// sub-episode has no step (from = NaN), and then, like for a zero-size step, overshoot and rise
// time are NaN and the settling band is 2 % of |to| instead of 2 % of |to - from|.
//
// Definitions, with t_rel = t_k - t_start and rectangle sums over the segment's steps:
//   IAE = sum |e_k| dt,  ISE = sum e_k^2 dt,  ITAE = sum t_rel |e_k| dt;
//   overshoot = 100 * max(0, max_k (y_k - to) * sign(to - from)) / |to - from| (percent of the
//     step, beyond the new setpoint in the direction of the step; 0 if it never crosses);
//   rise time = t90 - t10, the first times the normalised response (y - from) / (to - from)
//     reaches 0.1 and 0.9, linearly interpolated between samples; NaN if 0.9 is never reached;
//   settling time = the t_rel from which |e| stays within the band until the segment ends,
//     linearly interpolated between the last sample outside the band and the next; 0 when no
//     sample is outside; NaN when the last sample is outside (it never settles).
// Input variation of step k is |u_k - u_{k-1}|, with u_{-1} the loop's initial inputs (the same
// u_{-1} as the input-change cost). Its segments are bounded by a change of ANY setpoint, since
// an input is not tied to one loop.

#include <cstddef>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/loop_settings.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/scenario.hpp"

namespace gs {

struct StepMetrics {
  std::string controlled;
  std::size_t sub_episode = 0;
  std::size_t start_step = 0;                              ///< first step of the segment
  std::size_t end_step = 0;                                ///< one past its last step
  double start_time = 0.0;                                 ///< t of start_step
  double from = std::numeric_limits<double>::quiet_NaN();  ///< setpoint before (NaN: first)
  double to = 0.0;                                         ///< setpoint in force
  double iae = 0.0;
  double ise = 0.0;
  double itae = 0.0;
  double overshoot_percent = std::numeric_limits<double>::quiet_NaN();
  double rise_time = std::numeric_limits<double>::quiet_NaN();
  double settling_time = std::numeric_limits<double>::quiet_NaN();
  double final_error = 0.0;  ///< e at the segment's last step
};

/// Total variation of one input over one segment (steps [start_step, end_step)).
struct InputVariation {
  std::string input;
  std::size_t sub_episode = 0;
  std::size_t start_step = 0;
  std::size_t end_step = 0;
  double total_variation = 0.0;
};

/// A loop's integral errors over the whole trajectory.
struct LoopTotals {
  std::string controlled;
  double iae = 0.0;
  double ise = 0.0;
};

/// An input's total variation over the whole trajectory and per sub-episode.
struct InputTotals {
  std::string input;
  double total_variation = 0.0;
  std::vector<double> per_sub_episode;
};

struct TrajectoryMetrics {
  std::vector<StepMetrics> steps;  ///< loop by loop, then sub-episode, then segment
  std::vector<InputVariation> input_segments;
  std::vector<LoopTotals> loops;
  std::vector<InputTotals> inputs;
};

/// The thresholds of the definitions above.
struct MetricsOptions {
  double settling_band = 0.02;  ///< fraction of |step| (or of |setpoint| without a step)
  double rise_low = 0.1;
  double rise_high = 0.9;
};

/// Metrics of `trajectory` (columns as ClosedLoop::trajectory_columns(); the columns used are
/// sub_episode, step, the time column (Trajectory::time_column()), <c>_sp and <c> per
/// loop.controlled_names, and one per input name). `initial_controlled[i][j]` is controlled
/// variable j's value at the start of sub-episode i. Uses loop.dt and loop.initial_inputs. Throws
/// gs::Error on a missing column or sub-episode.
TrajectoryMetrics compute_metrics(const Trajectory& trajectory, const LoopSettings& loop,
                                  const std::vector<std::string>& input_names,
                                  const std::vector<std::vector<double>>& initial_controlled,
                                  const MetricsOptions& options = {});

/// The same for a trajectory that ClosedLoop::run recorded from `plant` through `scenario`.
TrajectoryMetrics compute_metrics(const Trajectory& trajectory, const LoopSettings& loop,
                                  const Plant& plant, const Scenario& scenario,
                                  const MetricsOptions& options = {});

/// Columns prepended to every CSV row, e.g. {{"controller", "cirl"}, {"seed", "3"}}, so rows of
/// several runs can share one file.
using CsvLabels = std::vector<std::pair<std::string, std::string>>;

/// One row per StepMetrics; NaN is written as "nan". `header` false leaves out the header line.
std::string step_metrics_csv(const TrajectoryMetrics& metrics, const CsvLabels& labels = {},
                             bool header = true);
/// One row per InputVariation.
std::string input_variation_csv(const TrajectoryMetrics& metrics, const CsvLabels& labels = {},
                                bool header = true);
/// Writes step_metrics.csv and input_variation.csv into `directory` (which must exist).
void write_metrics_csv(const TrajectoryMetrics& metrics, const std::filesystem::path& directory);

/// {"steps": [...], "input_segments": [...], "loops": [...], "inputs": [...]}; NaN becomes null.
nlohmann::json to_json(const TrajectoryMetrics& metrics);

}  // namespace gs
