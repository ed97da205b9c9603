#pragma once
// The design request of the command line, shared by `gainsched design EXPERIMENT --controller
// NAME --schedule-on VAR --grid LO:HI:N [--at VAR=VALUE] [--rule R] [--tau-c T]
// [--response linear|nonlinear] [--optimise OPTIMIZER [--optimise-settings YAML]
// [--optimise-evaluations N] [--optimise-seed S] [--optimise-smoothness W]] [--threshold K=V]
// [--strict] [--into EXP --as NAME] [--name TABLE] [--out DIR] [--force]`
// (a gain_table controller designed from the model:
// gainsched/engine/design/gain_schedule_design.hpp, its files: design_report.hpp) and
// `gainsched analyze operating-points EXPERIMENT` with the same request options: the operating
// points alone.

#include <string>

#include <CLI/CLI.hpp>

#include "gainsched/engine/design/design_arguments.hpp"

namespace gs::cli {

/// The request's options (design_arguments.hpp, shared with Python), and the command's own.
struct DesignOptions : design::DesignArguments {
  std::string experiment;
  bool strict = false;  // exit 1 when a breakpoint's verdict is failed
  std::string into;     // an experiment to compare the table in (--into)
  std::string as;       // the name of the experiment --into writes
  std::string out;      // empty: results/<experiment>/design-<name> (operating-points:
                        // analyze-operating-points)
  bool force = false;
  bool plot = false;  // design, analyze linear: also draw the linear analysis' figures
};

/// --controller, --schedule-on, --grid and --at: what `design` and `analyze operating-points`
/// solve for (required by `design`; `analyze` checks them only for operating-points).
void add_design_request_options(CLI::App& command, DesignOptions& options, bool required);

/// `analyze operating-points` (run by `analyze`, whose --out and --force `options` carries).
int analyze_operating_points(const DesignOptions& options);

}  // namespace gs::cli
