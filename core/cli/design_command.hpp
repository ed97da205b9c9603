#pragma once
// The design request of the command line, shared by `gainsched design EXPERIMENT --controller
// NAME --schedule-on VAR --grid LO:HI:N [--at VAR=VALUE] [--rule R] [--tau-c T]
// [--response linear|nonlinear] [--optimise OPTIMIZER [--optimise-settings YAML]
// [--optimise-evaluations N] [--optimise-seed S]] [--name TABLE] [--out DIR] [--force]`
// (a gain_table controller designed from the model:
// gainsched/engine/design/gain_schedule_design.hpp, its files: design_report.hpp) and
// `gainsched analyze operating-points EXPERIMENT` with the same request options: the operating
// points alone.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace gs::cli {

struct DesignOptions {
  std::string experiment;
  std::string controller;
  std::string schedule_on;
  std::string grid;             // "LO:HI:N" or "v1,v2,..."
  std::vector<std::string> at;  // "VAR=VALUE"
  std::string rule = "simc-pi";
  std::string tau_c;  // empty: each loop's theta
  std::string response = "linear";
  std::string optimise;  // empty: the rule's gains; else an optimizer plugin ("optimise locally")
  std::string optimise_settings = "{}";
  std::size_t optimise_evaluations = 200;
  std::uint64_t optimise_seed = 0;
  std::string name;  // empty: designed_<rule>, dashes as underscores
  std::string out;   // empty: results/<experiment>/design-<name> (operating-points:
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
