#pragma once
// The files of a gain schedule design (gain_schedule_design.hpp) and of its operating points
// alone, as `gainsched design` and `gainsched analyze operating-points` write them: the designed
// table (controller.yaml, experiment.yaml), what was computed (operating_points.csv,
// local_designs.csv, report.json) and the operating-points figure (operating_points.gp, .png).
// Here rather than in the command so that every front end writes the same bytes.

#include <filesystem>
#include <string>
#include <vector>

#include "gainsched/engine/design/gain_schedule_design.hpp"
#include "gainsched/engine/design/operating_points.hpp"

namespace gs {
class Experiment;
class Plant;
}  // namespace gs

namespace gs::design {

/// operating_points.csv: per point, the controlled variables' setpoints (<state>_sp), every
/// input and state, and the search's status, residual, iterations, rcond and problem.
std::string operating_points_csv(const Plant& plant, const OperatingPointProblem& problem,
                                 const std::vector<OperatingPoint>& points);

/// The gnuplot script drawing `figure`: the manipulated inputs against the scheduled setpoint,
/// one panel each, a gap where a point was not found.
std::string operating_points_plot(const Plant& plant, const OperatingPointSetup& setup,
                                  const std::vector<OperatingPoint>& points,
                                  const std::string& figure);

/// local_designs.csv: per loop of every designed point, its fitted model, the written gains and
/// the closed-loop check.
std::string local_designs_csv(const GainScheduleDesign& result);

/// report.json (two-space indented, ending in a newline): the request, the plant's names and
/// every point with its local model, loops and check.
std::string design_report_json(const Experiment& experiment, const GainScheduleDesign& result);

/// Writes operating_points.csv into `out` and, when a point was found, draws the figure
/// operating_points.png with gnuplot (script operating_points.gp); with no point found, removes
/// the script and figure of an earlier analysis instead. Returns why the figure could not be
/// drawn, empty when it was or when there was nothing to draw.
std::string write_operating_points(const Plant& plant, const OperatingPointSetup& setup,
                                   const std::vector<OperatingPoint>& points,
                                   const std::filesystem::path& out);

/// Writes operating_points.csv, local_designs.csv and report.json into `out`: what was computed,
/// also when no point gave a usable design (NoUsableDesign::design()).
void write_design_report(const Experiment& experiment, const GainScheduleDesign& result,
                         const std::filesystem::path& out);

/// Writes controller.yaml (the designed table) and experiment.yaml (an experiment that includes
/// `experiment_file` and runs the table) into `out`, each starting with `header` (comment lines
/// saying how they were made).
void write_designed_table(const Experiment& experiment,
                          const std::filesystem::path& experiment_file,
                          const GainScheduleDesign& result, const std::string& header,
                          const std::filesystem::path& out);

/// Removes the controller.yaml and experiment.yaml of an earlier design from `out`: after a
/// failed design they would not belong to the report written there.
void remove_designed_table(const std::filesystem::path& out);

}  // namespace gs::design
