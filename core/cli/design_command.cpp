#include "design_command.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "command_options.hpp"
#include "commands.hpp"
#include "gainsched/engine/design/design_report.hpp"
#include "gainsched/engine/design/gain_schedule_design.hpp"
#include "gainsched/engine/design/linear_analysis.hpp"
#include "gainsched/engine/design/tuning_rules.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/experiment/identifier.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "output.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

namespace {

std::optional<double> parse_number(const std::string& text) {
  if (text.empty())
    return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(value))
    return std::nullopt;
  return value;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t end = text.find(separator, begin);
    parts.push_back(text.substr(begin, end - begin));
    if (end == std::string::npos)
      return parts;
    begin = end + 1;
  }
}

std::vector<double> parse_grid(const std::string& text) {
  const auto refuse = [&text]() {
    return ConfigError(fmt::format(
        "--grid '{}': expected LO:HI:N (N evenly spaced values from LO to HI, 1 <= N <= {}, "
        "limits::design_grid_points) or a comma-separated list of at most {} numbers",
        text, limits::design_grid_points, limits::design_grid_points));
  };
  std::vector<double> grid;
  if (text.find(':') != std::string::npos) {
    const auto parts = split(text, ':');
    if (parts.size() != 3)
      throw refuse();
    const auto low = parse_number(parts[0]);
    const auto high = parse_number(parts[1]);
    const auto count = parse_number(parts[2]);
    if (!low || !high || !count || *count < 1 ||
        *count > static_cast<double>(limits::design_grid_points) || std::floor(*count) != *count ||
        (*count > 1 && !(*low < *high)))
      throw refuse();
    const auto n = static_cast<std::size_t>(*count);
    for (std::size_t i = 0; i < n; ++i) {
      const double value =
          n == 1 ? *low
                 : *low + (*high - *low) * static_cast<double>(i) / static_cast<double>(n - 1);
      // 0.30000000000000004 is 0.3 to the user: round away the division's last bits.
      grid.push_back(std::stod(fmt::format("{:.12g}", value)));
    }
    return grid;
  }
  for (const auto& part : split(text, ',')) {
    const auto value = parse_number(part);
    if (!value || grid.size() == limits::design_grid_points)
      throw refuse();
    grid.push_back(*value);
  }
  return grid;
}

design::DesignRequest make_request(const DesignOptions& options) {
  design::DesignRequest request;
  request.controller = options.controller;
  request.schedule_on = options.schedule_on;
  request.grid = parse_grid(options.grid);
  for (const auto& entry : options.at) {
    const std::size_t equals = entry.find('=');
    const auto value =
        equals == std::string::npos ? std::nullopt : parse_number(entry.substr(equals + 1));
    if (!value || equals == 0) {
      throw ConfigError(fmt::format("--at '{}': expected VARIABLE=VALUE, e.g. --at V=100", entry));
    }
    request.at[entry.substr(0, equals)] = *value;
  }
  request.rule = design::parse_tuning_rule(options.rule);
  if (!options.tau_c.empty()) {
    const auto tau_c = parse_number(options.tau_c);
    if (!tau_c || *tau_c <= 0.0) {
      throw ConfigError(fmt::format("--tau-c '{}': expected a positive closed-loop time constant",
                                    options.tau_c));
    }
    request.tau_c = tau_c;
  }
  request.nonlinear_response = options.response == "nonlinear";
  if (!options.optimise.empty()) {
    if (options.optimise_evaluations == 0) {
      throw ConfigError("--optimise-evaluations 0: expected at least 1 evaluation at each point");
    }
    request.optimise =
        design::LocalOptimisation{options.optimise, options.optimise_settings,
                                  options.optimise_evaluations, options.optimise_seed};
  }
  request.table_name = options.name;
  if (request.table_name.empty()) {
    request.table_name = std::string("designed_") + design::to_string(request.rule);
    for (char& c : request.table_name) {
      if (c == '-')
        c = '_';
    }
  }
  return request;
}

void report_problem(const Plant& plant, const design::OperatingPointSetup& setup,
                    const design::OperatingPoint& point, const std::string& problem) {
  std::fprintf(stderr, "warning: %s = %s: %s\n",
               plant.states()[setup.problem.controlled[setup.scheduled]].name.c_str(),
               fmt::format("{:g}", point.targets[setup.scheduled]).c_str(), problem.c_str());
}

void report_unfound(const Plant& plant, const design::OperatingPointSetup& setup,
                    const std::vector<design::OperatingPoint>& points) {
  for (const auto& point : points) {
    if (!point.found())
      report_problem(plant, setup, point, point.problem);
  }
}

/// A printable form of a command-line value: control characters and bytes that are not ASCII
/// as \xNN.
std::string printable(const std::string& text) {
  std::string s;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    s += byte < 0x20 || byte >= 0x7F ? fmt::format("\\x{:02x}", byte) : std::string(1, c);
  }
  return s;
}

// The written controller's name (--name, or the default) must be an identifier, make the written
// experiment's name (<experiment>_<name>) one, and be new to the experiment, whose controllers
// the written experiment includes: checked before anything is designed or written.
void check_table_name(const Experiment& experiment, const std::string& name, bool from_option) {
  const std::string option = from_option ? fmt::format("--name '{}'", printable(name))
                                         : fmt::format("the default --name '{}'", name);
  const std::string rule = fmt::format(
      "a name that becomes a file or folder name is 1 to {} bytes of UTF-8 without '/', '\\', "
      "quotes, '..' or control characters, not starting with '.' or '-'",
      limits::identifier_bytes);
  if (const std::string problem = identifier_problem(name); !problem.empty())
    throw ConfigError(fmt::format("{}: the controller name {}: {}", option, problem, rule));
  const std::string written = experiment.name() + "_" + name;
  if (const std::string problem = identifier_problem(written); !problem.empty()) {
    const std::size_t room = limits::identifier_bytes > experiment.name().size() + 1
                                 ? limits::identifier_bytes - experiment.name().size() - 1
                                 : 0;
    throw ConfigError(fmt::format(
        "{}: the written experiment's name '{}' (<experiment>_<name>) {}: give a name of at most "
        "{} bytes ({}; experiment '{}')",
        option, printable(written), problem, room, rule, experiment.name()));
  }
  std::vector<std::string> names;
  for (const auto& controller : experiment.controllers()) {
    if (controller.name == name) {
      for (const auto& other : experiment.controllers())
        names.push_back(other.name);
      throw ConfigError(fmt::format(
          "{}: experiment '{}' already has a controller named '{}' (controllers: {}); the "
          "written experiment includes them, so give the designed table another name",
          option, experiment.name(), name, fmt::join(names, ", ")));
    }
  }
}

// The controllers whose settings have loops: (the pairing and PID conventions a design uses).
std::vector<std::string> loop_controllers(const Experiment& experiment) {
  std::vector<std::string> names;
  for (const auto& controller : experiment.controllers()) {
    if (controller.settings.find("loops"))
      names.push_back(controller.name);
  }
  return names;
}

// The controlled variables of a controller's loops (their `measured`), for messages.
std::vector<std::string> loop_variables(const Experiment& experiment, const std::string& name) {
  std::vector<std::string> variables;
  for (const auto& controller : experiment.controllers()) {
    const auto loops = controller.name == name ? controller.settings.find("loops") : std::nullopt;
    if (!loops || !loops->is_sequence())
      continue;
    for (std::size_t i = 0; i < loops->size(); ++i) {
      if (const auto measured = loops->at(i).find("measured"); measured && measured->is_scalar())
        variables.push_back(measured->as_string());
    }
  }
  return variables;
}

// `analyze operating-points` takes these as options of `analyze`, where they cannot be
// required: --controller defaults to the only controller with loops, the others are needed.
DesignOptions complete_operating_points_request(const Experiment& experiment,
                                                DesignOptions options) {
  if (options.controller.empty()) {
    const auto candidates = loop_controllers(experiment);
    if (candidates.size() != 1) {
      throw ConfigError(fmt::format(
          "analyze operating-points needs --controller NAME: the controller whose loops give the "
          "pairing and PID conventions, one with loops: (a pid, cirl or gain_table); {}",
          candidates.empty() ? std::string("experiment '") + experiment.name() + "' has none"
                             : fmt::format("experiment '{}' has {}", experiment.name(),
                                           fmt::join(candidates, ", "))));
    }
    options.controller = candidates.front();
  }
  if (options.schedule_on.empty()) {
    (void)experiment.controller_spec(options.controller);  // an unknown one is named first
    throw ConfigError(fmt::format(
        "analyze operating-points needs --schedule-on VAR: the controlled variable of a loop of "
        "controller '{}' to sweep ({})",
        options.controller, fmt::join(loop_variables(experiment, options.controller), ", ")));
  }
  if (options.grid.empty()) {
    throw ConfigError(
        "analyze operating-points needs --grid: the values of the scheduled setpoint, LO:HI:N (N "
        "evenly spaced values from LO to HI) or v1,v2,...");
  }
  return options;
}

}  // namespace

int analyze_operating_points(const DesignOptions& given) {
  const auto experiment = Experiment::load(given.experiment);
  const DesignOptions options = complete_operating_points_request(*experiment, given);
  const design::DesignRequest request = make_request(options);
  const fs::path out = options.out.empty()
                           ? default_output_folder(experiment->name(), "analyze-operating-points")
                           : fs::path(options.out);
  const OutputClaim claim = prepare_output(
      out, {"operating_points.csv", "operating_points.gp", "operating_points.png"}, options.force);
  const Plant& plant = experiment->plant();
  const design::OperatingPointSetup setup = design::operating_point_setup(*experiment, request);
  const auto points = design::continue_operating_points(
      plant, setup.problem, setup.base_targets, setup.scheduled, request.grid, setup.start, {});
  const std::string figure_problem = design::write_operating_points(plant, setup, points, out);
  if (!figure_problem.empty())
    std::fprintf(stderr, "warning: %s\n", figure_problem.c_str());
  std::size_t found = 0;
  for (const auto& point : points)
    found += point.found() ? 1 : 0;
  report_unfound(plant, setup, points);
  std::printf("%s\n", fmt::format("{} of {} operating points found on plant '{}'{}", found,
                                  points.size(), experiment->plant_plugin(),
                                  found == 0 ? " (no figure: nothing to draw)" : "")
                          .c_str());
  std::printf("results in %s\n", out.string().c_str());
  // Like a failed check: the analysis ran, and found nothing the grid asked for.
  return found == 0 ? 1 : 0;
}

namespace {

// --plot: bode.png and step_responses.png of every breakpoint's loops.
void plot_linear_analysis(const Experiment& experiment, const design::GainScheduleDesign& result,
                          const fs::path& out) {
  std::vector<std::string> labels;
  std::vector<std::vector<design::LoopLinearAnalysis>> curves;
  for (const auto& designed : result.points) {
    if (!designed.usable())
      continue;
    labels.push_back(fmt::format("{} = {:g}", result.request.schedule_on,
                                 designed.point.targets[result.setup.scheduled]));
    curves.push_back(design::analyse_designed_point(experiment, result, designed));
  }
  std::string problem;
  design::write_linear_plots(labels, curves, std::string(experiment.plant().time_unit()), out,
                             problem);
  if (!problem.empty())
    std::fprintf(stderr, "warning: %s\n", problem.c_str());
}

int design(const DesignOptions& options) {
  const auto experiment = Experiment::load(options.experiment);
  const design::DesignRequest request = make_request(options);
  check_table_name(*experiment, request.table_name, !options.name.empty());
  const fs::path out = options.out.empty() ? default_output_folder(experiment->name(),
                                                                   "design-" + request.table_name)
                                           : fs::path(options.out);
  // With --plot, also the linear analysis' figures (linear_analysis.hpp).
  const OutputClaim claim =
      options.plot ? prepare_output(out,
                                    {"controller.yaml", "experiment.yaml", "operating_points.csv",
                                     "local_designs.csv", "report.json", "margins.csv", "bode.gp",
                                     "bode.png", "step_responses.gp", "step_responses.png"},
                                    options.force)
                   : prepare_output(out,
                                    {"controller.yaml", "experiment.yaml", "operating_points.csv",
                                     "local_designs.csv", "report.json", "margins.csv"},
                                    options.force);
  const design::GainScheduleDesign result = [&] {
    try {
      return design::design_gain_schedule(*experiment, request);
    } catch (const design::NoUsableDesign& failed) {
      // What was computed says why; a table of an earlier design (overwritten with --force)
      // would not belong to it.
      design::write_design_report(*experiment, failed.design(), out);
      design::remove_designed_table(out);
      throw ConfigError(
          fmt::format("{}\n(what was computed is in {}: local_designs.csv, "
                      "operating_points.csv, report.json)",
                      failed.what(), out.string()));
    }
  }();
  const Plant& plant = experiment->plant();

  const std::string header =
      fmt::format("# gainsched design {} --controller {} --schedule-on {} --grid {} --rule {}{}\n",
                  options.experiment, options.controller, options.schedule_on, options.grid,
                  design::to_string(request.rule),
                  request.tau_c ? fmt::format(" --tau-c {}", *request.tau_c) : std::string());
  design::write_designed_table(*experiment, options.experiment, result, header, out);
  design::write_design_report(*experiment, result, out);
  for (const auto& designed : result.points) {
    if (!designed.usable())
      report_problem(plant, result.setup, designed.point, designed.problem);
  }
  if (options.plot)
    plot_linear_analysis(*experiment, result, out);

  std::printf("%s\n",
              fmt::format("gain table '{}' ({}) on {}: {} breakpoint(s) of {}", request.table_name,
                          design::to_string(request.rule), request.schedule_on,
                          result.breakpoints.size(), request.grid.size())
                  .c_str());
  bool noted = false;
  for (const auto& designed : result.points) {
    if (!designed.usable())
      continue;
    for (const auto& loop : designed.loops) {
      noted = noted || !loop.note.empty();
      std::printf("%s\n",
                  fmt::format("  {} = {:<6g} {} <- {}: {} K = {:.4g}, tau = {:.4g}, theta = "
                              "{:.4g}: kp = {:.4g}, tau_i = {:.4g}, tau_d = {:.4g}{}",
                              request.schedule_on, designed.point.targets[result.setup.scheduled],
                              loop.measured, loop.input, design::to_string(loop.model.kind),
                              loop.model.gain, loop.model.time_constant, loop.model.dead_time,
                              loop.written.kp, loop.written.tau_i, loop.written.tau_d,
                              loop.note.empty() ? "" : " *")
                      .c_str());
    }
  }
  for (const auto& designed : result.points) {
    if (!std::isnan(designed.optimised_cost)) {
      std::printf("%s\n",
                  fmt::format("  {} = {:<6g} {}: check cost {:.6g} -> {:.6g}", request.schedule_on,
                              designed.point.targets[result.setup.scheduled], designed.rule,
                              designed.rule_cost, designed.optimised_cost)
                      .c_str());
    }
  }
  if (noted)
    std::printf("* see the note in local_designs.csv (bounds widened, rule failures)\n");
  std::printf("results in %s\n", out.string().c_str());
  return 0;
}

}  // namespace

void add_design_request_options(CLI::App& command, DesignOptions& options, bool required) {
  auto* controller = command.add_option(
      "--controller", options.controller,
      "Controller whose loops give the pairing and PID conventions (operating-points, design)");
  auto* schedule = command.add_option("--schedule-on", options.schedule_on,
                                      "Controlled variable the table is scheduled on");
  auto* grid = command.add_option("--grid", options.grid,
                                  "Values of the scheduled setpoint: LO:HI:N or v1,v2,...");
  command.add_option("--at", options.at,
                     "Setpoint of another controlled variable, VAR=VALUE (repeatable)");
  if (required) {
    controller->required();
    schedule->required();
    grid->required();
  }
}

void register_design(CommandRegistry& commands) {
  const auto options = std::make_shared<DesignOptions>();
  CLI::App& command = commands.add(
      "design",
      "Design a gain_table controller from the model: operating points, local models, tuning "
      "rule, closed-loop checks",
      [options] { return design(*options); });
  command.add_option("experiment", options->experiment, "Experiment file (YAML)")->required();
  add_design_request_options(command, *options, true);
  command.add_option("--rule", options->rule, "Tuning rule (default simc-pi)")
      ->check(CLI::IsMember(design::tuning_rule_names()));
  command.add_option("--tau-c", options->tau_c,
                     "Closed-loop time constant (lambda) of every loop (default: its theta)");
  command
      .add_option("--response", options->response,
                  "Fit the models to the linear model's or the nonlinear plant's step response")
      ->check(CLI::IsMember({"linear", "nonlinear"}));
  command.add_option("--optimise", options->optimise,
                     "Then tune each point's gains with this optimizer plugin on the point's "
                     "closed-loop check, from the rule's gains");
  command.add_option("--optimise-settings", options->optimise_settings,
                     "The optimizer's settings, YAML (default {})");
  command
      .add_option("--optimise-evaluations", options->optimise_evaluations,
                  "Evaluations at each point (default 200)")
      ->check(whole_number(1, limits::training_evaluations,
                           "a number of evaluations (limits::training_evaluations)"));
  command
      .add_option("--optimise-seed", options->optimise_seed,
                  "Seed of the local optimisation (default 0)")
      ->check(whole_number(0, kAnySeed, "a seed"));
  command.add_option("--name", options->name,
                     "Name of the written controller (default designed_<rule>)");
  command.add_option("--out", options->out, "Output folder")->check(folder());
  command.add_flag("--force", options->force, "Overwrite existing results");
  command.add_flag("--plot", options->plot,
                   "Also draw the loops' Bode plots and step responses with gnuplot");
}

}  // namespace gs::cli
