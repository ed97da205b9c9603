#pragma once
// A design request as its front ends spell it: the options of `gainsched design` and `gainsched
// analyze operating-points` (--grid LO:HI:N, --at VAR=VALUE, --rule, ...) and the keyword
// arguments of Python's Experiment.design() and .operating_points(), which have the same names
// and defaults. Here rather than in the command so that both read them, refuse them and write
// their files alike.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "gainsched/engine/design/gain_schedule_design.hpp"

namespace gs {
class Experiment;
}

namespace gs::design {

/// How messages name an argument: "--tau-c" on the command line, "tau_c=" in Python.
enum class ArgumentSpelling { command_line, python };

struct DesignArguments {
  std::string controller;
  std::string schedule_on;
  std::string grid;             ///< "LO:HI:N" or "v1,v2,..."
  std::vector<std::string> at;  ///< "VAR=VALUE"
  std::string rule = "simc-pi";
  std::string tau_c;  ///< empty: each loop's theta
  std::string response = "linear";
  std::string optimise;  ///< empty: the rule's gains; else an optimizer plugin ("optimise locally")
  std::string optimise_settings = "{}";
  std::size_t optimise_evaluations = 0;  ///< 0: kEvaluationsPerGain per gain
  std::uint64_t optimise_seed = 0;
  double optimise_smoothness = 0.0;     ///< weight of the gain jumps between breakpoints
  std::vector<std::string> thresholds;  ///< "KEY=VALUE" (verdict_threshold_names())
  std::string name;                     ///< empty: designed_<rule>, dashes as underscores
  ArgumentSpelling spelling = ArgumentSpelling::command_line;
};

/// "--tau-c" or "tau_c=": `option` (its command-line name without dashes) as `spelling` writes it.
std::string argument_name(ArgumentSpelling spelling, std::string_view option);

/// The grid of --grid: N evenly spaced values from LO to HI ("LO:HI:N", each rounded to 12
/// significant digits) or a comma-separated list; ConfigError for anything else or more than
/// limits::design_grid_points values.
std::vector<double> parse_design_grid(const std::string& text, ArgumentSpelling spelling);

/// The request `arguments` spell (ConfigError naming the argument and what it expects).
DesignRequest design_request(const DesignArguments& arguments);

/// Refuses (ConfigError) a written controller's name that is no identifier, that makes the
/// written experiment's name (<experiment>_<name>) none, or that the experiment already has (the
/// written experiment includes its controllers): checked before anything is designed or written.
void check_table_name(const Experiment& experiment, const DesignArguments& arguments,
                      const DesignRequest& request);

/// `analyze operating-points` (and Python's operating_points()) take the request's arguments as
/// optional ones: the controller defaults to the experiment's only one with loops:, the others
/// are needed (ConfigError naming what to give, and the choices).
DesignArguments complete_operating_points_arguments(const Experiment& experiment,
                                                    DesignArguments arguments);

/// The comment lines heading controller.yaml and experiment.yaml: the `gainsched design` command
/// that makes them, with `experiment_file` as given.
std::string designed_table_header(const std::string& experiment_file,
                                  const DesignArguments& arguments, const DesignRequest& request);

/// design_gain_schedule() with every file of `gainsched design` written into `out` (which must
/// exist): design_report.hpp's report files and the designed table. When no point gives a usable
/// design, the report of what was computed is written, an earlier table removed, and ConfigError
/// thrown with NoUsableDesign's message and the folder.
GainScheduleDesign design_into_folder(const Experiment& experiment,
                                      const std::filesystem::path& experiment_file,
                                      const DesignRequest& request, const std::string& header,
                                      const std::filesystem::path& out);

}  // namespace gs::design
