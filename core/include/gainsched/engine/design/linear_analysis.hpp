#pragma once
// Linear analysis of a PID-type controller's loops at an operating point (loop_margins.hpp on
// the plant's linearisation there, local_model.hpp): per loop, the sampled plant from its input
// to its controlled state (the other loops open), behind the loop's input delay, under the gains
// the controller uses there, in the PID layer's conventions. For `gainsched design` (every
// breakpoint with the designed table's gains: report.json's `margins`, margins.csv, the figures
// of --plot) and `gainsched analyze linear` (any controller with loops: at any operating point,
// with the gains it reports as signals kp_<measured>, tau_i_<measured>, tau_d_<measured>).

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/engine/design/gain_schedule_design.hpp"
#include "gainsched/engine/design/local_model.hpp"
#include "gainsched/engine/design/loop_margins.hpp"
#include "gainsched/pid_law.hpp"

namespace gs {
class Experiment;
}

namespace gs::design {

struct LoopLinearAnalysis {
  std::string measured;
  std::string input;
  PidGains gains;  ///< as the PID layer uses them (tau_i without tau_i_offset)
  PidOptions options;
  std::size_t input_delay_steps = 0;
  double dt = 0.0;
  LoopAnalysis analysis;
};

/// Every loop of `setup` at the point whose linearisation is `model`, loop l with gains[l].
std::vector<LoopLinearAnalysis> analyse_loops(const Experiment& experiment,
                                              const OperatingPointSetup& setup,
                                              const LinearModel& model,
                                              const std::vector<PidGains>& gains,
                                              const PidOptions& options);

/// A usable point of a design, with the written table's gains and conventions (empty for a point
/// that is not usable).
std::vector<LoopLinearAnalysis> analyse_designed_point(const Experiment& experiment,
                                                       const GainScheduleDesign& design,
                                                       const DesignedPoint& point);

/// report.json's `margins` of a point: per loop, the gains and the margins (null for an infinite
/// margin: no crossover).
nlohmann::json margins_json(const std::vector<LoopLinearAnalysis>& loops);

/// The header of margins.csv, and one row per loop; `leading` holds the first columns (the
/// point's setpoints) as text.
std::string margins_csv_header(const std::vector<std::string>& leading_names);
std::string margins_csv_rows(const std::vector<std::string>& leading,
                             const std::vector<LoopLinearAnalysis>& loops);

/// margins.csv of a design: per usable point and loop, the scheduled setpoint and the margins.
std::string design_margins_csv(const Experiment& experiment, const GainScheduleDesign& design);

/// Draws bode.png (|L| and its phase) and step_responses.png (the plant's unit input step and
/// the closed loop's unit setpoint step, with its input) into `out` with gnuplot (scripts
/// bode.gp, step_responses.gp), one curve per entry of `curves` (labelled by `labels`) and loop.
/// Returns the figures drawn; empty, saying why in `problem`, when gnuplot failed.
std::vector<std::filesystem::path> write_linear_plots(
    const std::vector<std::string>& labels,
    const std::vector<std::vector<LoopLinearAnalysis>>& curves, const std::string& time_unit,
    const std::filesystem::path& out, std::string& problem);

/// `analyze linear`: the controller's loops at the operating point where each of its controlled
/// variables rests at its value in `at` (every one needed), the other inputs, disturbances and
/// parameters as the operating points of a design hold them.
struct ControllerLinearAnalysis {
  std::string controller;
  OperatingPointSetup setup;
  OperatingPoint point;
  LinearModel model;
  std::vector<LoopLinearAnalysis> loops;
};
ControllerLinearAnalysis analyse_controller_at(const Experiment& experiment,
                                               const std::string& controller,
                                               const std::map<std::string, double>& at);

/// linear.json of `analyze linear` (two-space indented, ending in a newline).
std::string controller_linear_json(const Experiment& experiment,
                                   const ControllerLinearAnalysis& analysis);

}  // namespace gs::design
