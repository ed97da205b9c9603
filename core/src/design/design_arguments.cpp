#include "gainsched/engine/design/design_arguments.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/engine/design/design_report.hpp"
#include "gainsched/engine/design/tuning_rules.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/experiment/identifier.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"

namespace gs::design {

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

/// "--grid 'x'" or "grid='x'": an argument and its value as the user wrote them.
std::string given(ArgumentSpelling spelling, std::string_view option, const std::string& value) {
  return fmt::format("{}{}'{}'", argument_name(spelling, option),
                     spelling == ArgumentSpelling::command_line ? " " : "", value);
}

/// "--controller NAME" or "controller=NAME": what to give.
std::string needed(ArgumentSpelling spelling, std::string_view option, std::string_view what) {
  return fmt::format("{}{}{}", argument_name(spelling, option),
                     spelling == ArgumentSpelling::command_line ? " " : "", what);
}

/// A printable form of a given value: control characters and bytes that are not ASCII as \xNN.
std::string printable(const std::string& text) {
  std::string s;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    s += byte < 0x20 || byte >= 0x7F ? fmt::format("\\x{:02x}", byte) : std::string(1, c);
  }
  return s;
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

}  // namespace

std::string argument_name(ArgumentSpelling spelling, std::string_view option) {
  if (spelling == ArgumentSpelling::command_line)
    return fmt::format("--{}", option);
  std::string name(option);
  for (char& c : name) {
    if (c == '-')
      c = '_';
  }
  return name + "=";
}

std::vector<double> parse_design_grid(const std::string& text, ArgumentSpelling spelling) {
  const auto refuse = [&text, spelling]() {
    return ConfigError(fmt::format(
        "{}: expected LO:HI:N (N evenly spaced values from LO to HI, 1 <= N <= {}, "
        "limits::design_grid_points) or a comma-separated list of at most {} numbers",
        given(spelling, "grid", text), limits::design_grid_points, limits::design_grid_points));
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

DesignRequest design_request(const DesignArguments& arguments) {
  const ArgumentSpelling spelling = arguments.spelling;
  DesignRequest request;
  request.controller = arguments.controller;
  request.schedule_on = arguments.schedule_on;
  request.grid = parse_design_grid(arguments.grid, spelling);
  for (const auto& entry : arguments.at) {
    const std::size_t equals = entry.find('=');
    const auto value =
        equals == std::string::npos ? std::nullopt : parse_number(entry.substr(equals + 1));
    if (!value || equals == 0) {
      throw ConfigError(fmt::format(
          "{}: expected VARIABLE=VALUE, e.g. {}", given(spelling, "at", entry),
          spelling == ArgumentSpelling::command_line ? "--at V=100"
                                                     : "at=['V=100'] or at={'V': 100}"));
    }
    request.at[entry.substr(0, equals)] = *value;
  }
  request.rule = parse_tuning_rule(arguments.rule);
  if (!arguments.tau_c.empty()) {
    const auto tau_c = parse_number(arguments.tau_c);
    if (!tau_c || *tau_c <= 0.0) {
      throw ConfigError(fmt::format("{}: expected a positive closed-loop time constant",
                                    given(spelling, "tau-c", arguments.tau_c)));
    }
    request.tau_c = tau_c;
  }
  if (arguments.response != "linear" && arguments.response != "nonlinear") {
    throw ConfigError(
        fmt::format("{}: expected linear or nonlinear (the step response the models "
                    "are fitted to)",
                    given(spelling, "response", arguments.response)));
  }
  request.nonlinear_response = arguments.response == "nonlinear";
  if (!arguments.optimise.empty()) {
    if (arguments.optimise_evaluations > limits::training_evaluations) {
      throw ConfigError(fmt::format(
          "{}{}{}: expected at most {} evaluations at each point (limits::training_evaluations; "
          "0 for {} per gain)",
          argument_name(spelling, "optimise-evaluations"),
          spelling == ArgumentSpelling::command_line ? " " : "", arguments.optimise_evaluations,
          limits::training_evaluations, kEvaluationsPerGain));
    }
    if (!(arguments.optimise_smoothness >= 0.0) || !std::isfinite(arguments.optimise_smoothness)) {
      throw ConfigError(fmt::format(
          "{}{}{}: expected a finite weight >= 0", argument_name(spelling, "optimise-smoothness"),
          spelling == ArgumentSpelling::command_line ? " " : "", arguments.optimise_smoothness));
    }
    request.optimise = LocalOptimisation{arguments.optimise, arguments.optimise_settings,
                                         arguments.optimise_evaluations, arguments.optimise_seed,
                                         arguments.optimise_smoothness};
  }
  for (const auto& entry : arguments.thresholds) {
    const std::size_t equals = entry.find('=');
    const auto value =
        equals == std::string::npos ? std::nullopt : parse_number(entry.substr(equals + 1));
    if (!value || equals == 0) {
      throw ConfigError(fmt::format(
          "{}: expected KEY=VALUE, e.g. {} (keys: {})", given(spelling, "threshold", entry),
          spelling == ArgumentSpelling::command_line ? "--threshold overshoot_failed=150"
                                                     : "thresholds=['overshoot_failed=150']",
          fmt::join(verdict_threshold_names(), ", ")));
    }
    set_verdict_threshold(request.thresholds, entry.substr(0, equals), *value);
  }
  request.table_name = arguments.name;
  if (request.table_name.empty()) {
    request.table_name = std::string("designed_") + to_string(request.rule);
    for (char& c : request.table_name) {
      if (c == '-')
        c = '_';
    }
  }
  return request;
}

void check_table_name(const Experiment& experiment, const DesignArguments& arguments,
                      const DesignRequest& request) {
  const std::string& name = request.table_name;
  const std::string option = !arguments.name.empty()
                                 ? given(arguments.spelling, "name", printable(name))
                                 : "the default " + given(arguments.spelling, "name", name);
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

DesignArguments complete_operating_points_arguments(const Experiment& experiment,
                                                    DesignArguments arguments) {
  const ArgumentSpelling spelling = arguments.spelling;
  const std::string command = spelling == ArgumentSpelling::command_line
                                  ? "analyze operating-points"
                                  : "operating_points()";
  if (arguments.controller.empty()) {
    const auto candidates = loop_controllers(experiment);
    if (candidates.size() != 1) {
      throw ConfigError(fmt::format(
          "{} needs {}: the controller whose loops give the pairing and PID conventions, one "
          "with loops: (a pid, cirl or gain_table); {}",
          command, needed(spelling, "controller", "NAME"),
          candidates.empty() ? std::string("experiment '") + experiment.name() + "' has none"
                             : fmt::format("experiment '{}' has {}", experiment.name(),
                                           fmt::join(candidates, ", "))));
    }
    arguments.controller = candidates.front();
  }
  if (arguments.schedule_on.empty()) {
    (void)experiment.controller_spec(arguments.controller);  // an unknown one is named first
    throw ConfigError(fmt::format(
        "{} needs {}: the controlled variable of a loop of controller '{}' to sweep ({})", command,
        needed(spelling, "schedule-on", "VAR"), arguments.controller,
        fmt::join(loop_variables(experiment, arguments.controller), ", ")));
  }
  if (arguments.grid.empty()) {
    throw ConfigError(fmt::format(
        "{} needs {}: the values of the scheduled setpoint, LO:HI:N (N evenly spaced values from "
        "LO to HI) or v1,v2,...",
        command, spelling == ArgumentSpelling::command_line ? "--grid" : "grid="));
  }
  return arguments;
}

std::string designed_table_header(const std::string& experiment_file,
                                  const DesignArguments& arguments, const DesignRequest& request) {
  std::string at;  // the held setpoints belong to the command that made the files
  for (const auto& entry : arguments.at)
    at += " --at " + entry;
  return fmt::format(
      "# gainsched design {} --controller {} --schedule-on {} --grid {}{} --rule {}{}{}\n",
      experiment_file, arguments.controller, arguments.schedule_on, arguments.grid, at,
      to_string(request.rule),
      request.tau_c ? fmt::format(" --tau-c {}", *request.tau_c) : std::string(),
      request.optimise ? " --optimise " + arguments.optimise : std::string());
}

GainScheduleDesign design_into_folder(const Experiment& experiment, const fs::path& experiment_file,
                                      const DesignRequest& request, const std::string& header,
                                      const fs::path& out) {
  const GainScheduleDesign result = [&] {
    try {
      return design_gain_schedule(experiment, request);
    } catch (const NoUsableDesign& failed) {
      // What was computed says why; a table of an earlier design (overwritten with --force)
      // would not belong to it.
      write_design_report(experiment, failed.design(), out);
      remove_designed_table(out);
      throw ConfigError(
          fmt::format("{}\n(what was computed is in {}: local_designs.csv, "
                      "operating_points.csv, report.json)",
                      failed.what(), out.string()));
    }
  }();
  write_designed_table(experiment, experiment_file, result, header, out);
  write_design_report(experiment, result, out);
  return result;
}

}  // namespace gs::design
