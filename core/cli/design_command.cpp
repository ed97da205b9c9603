#include "design_command.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "gainsched/csv.hpp"
#include "gainsched/engine/design/gain_schedule_design.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/experiment/identifier.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/study/plots.hpp"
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

std::string operating_points_csv(const Plant& plant, const design::OperatingPointProblem& problem,
                                 const std::vector<design::OperatingPoint>& points) {
  std::vector<std::string> header;
  for (const std::size_t c : problem.controlled)
    header.push_back(plant.states()[c].name + "_sp");
  for (const auto& u : plant.inputs())
    header.push_back(u.name);
  for (const auto& x : plant.states())
    header.push_back(x.name);
  for (const char* column : {"status", "residual", "iterations", "rcond", "problem"})
    header.emplace_back(column);
  std::string csv = csv_row(header);
  for (const auto& point : points) {
    std::vector<std::string> row;
    for (const double r : point.targets)
      row.push_back(fmt::format("{:.17g}", r));
    for (const double u : point.inputs)
      row.push_back(fmt::format("{:.17g}", u));
    for (const double x : point.state)
      row.push_back(fmt::format("{:.17g}", x));
    row.emplace_back(design::to_string(point.status));
    row.push_back(fmt::format("{:.3g}", point.residual));
    row.push_back(fmt::format("{}", point.iterations));
    row.push_back(fmt::format("{:.3g}", point.reciprocal_condition));
    row.push_back(point.problem);
    csv += csv_row(row);
  }
  return csv;
}

/// The manipulated inputs against the scheduled setpoint, one panel each.
std::string operating_points_plot(const Plant& plant, const design::OperatingPointSetup& setup,
                                  const std::vector<design::OperatingPoint>& points,
                                  const std::string& figure) {
  const std::string x_name = plant.states()[setup.problem.controlled[setup.scheduled]].name;
  std::string s = "$points << EOD\n";
  for (const auto& point : points) {
    s += fmt::format("{:.17g}", point.targets[setup.scheduled]);
    for (const std::size_t j : setup.problem.manipulated)
      s += point.found() ? fmt::format(" {:.17g}", point.inputs[j]) : std::string(" NaN");
    s += "\n";
  }
  s += "EOD\n";
  const std::size_t panels = setup.problem.manipulated.size();
  s += fmt::format("set terminal pngcairo size 800,{}\nset output \"{}\"\n", 280 * panels + 60,
                   figure);
  s += fmt::format("set multiplot layout {},1 title \"operating points of plant '{}'\"\n", panels,
                   "plant");
  for (std::size_t k = 0; k < panels; ++k) {
    const InputInfo& u = plant.inputs()[setup.problem.manipulated[k]];
    s += fmt::format(
        "set xlabel \"{} setpoint\"\nset ylabel \"{} [{}]\"\nplot $points using 1:{} with "
        "linespoints title \"{}\"\n",
        x_name, u.name, u.unit, k + 2, u.name);
  }
  s += "unset multiplot\n";
  return s;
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

nlohmann::json matrix_rows(const Eigen::MatrixXd& m) {
  std::vector<std::vector<double>> rows(static_cast<std::size_t>(m.rows()));
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      rows[static_cast<std::size_t>(i)].push_back(m(i, j));
  }
  return rows;  // NaN (integrating pairs) becomes null
}

nlohmann::json gains_json(const PidGains& g) {
  return {{"kp", g.kp}, {"tau_i", g.tau_i}, {"tau_d", g.tau_d}};
}

nlohmann::json design_report(const Experiment& experiment,
                             const design::GainScheduleDesign& result) {
  const Plant& plant = experiment.plant();
  nlohmann::json points = nlohmann::json::array();
  for (const auto& designed : result.points) {
    const auto& point = designed.point;
    nlohmann::json p = {{"setpoints", point.targets},
                        {"status", design::to_string(point.status)},
                        {"problem", designed.problem},
                        {"inputs", point.inputs},
                        {"state", point.state},
                        {"residual", point.residual},
                        {"reciprocal_condition", point.reciprocal_condition}};
    if (!designed.loops.empty()) {
      p["A"] = matrix_rows(designed.model.a);
      p["B"] = matrix_rows(designed.model.b);
      p["Bd"] = matrix_rows(designed.model.bd);
      p["steady_state_gain"] = matrix_rows(designed.steady_state_gain);
      p["integrating_rate"] = matrix_rows(designed.integrating_rate);
      nlohmann::json loops = nlohmann::json::array();
      for (const auto& loop : designed.loops) {
        loops.push_back({{"measured", loop.measured},
                         {"input", loop.input},
                         {"model",
                          {{"kind", design::to_string(loop.model.kind)},
                           {"gain", loop.model.gain},
                           {"time_constant", loop.model.time_constant},
                           {"dead_time", loop.model.dead_time},
                           {"fit_error", loop.model.fit_error}}},
                         {"tuning_dead_time", loop.dead_time},
                         {"designed", gains_json(loop.designed)},
                         {"written", gains_json(loop.written)},
                         {"note", loop.note},
                         {"check",
                          {{"ran", loop.check.ran},
                           {"problem", loop.check.problem},
                           {"step", loop.check.step},
                           {"overshoot_percent", loop.check.overshoot_percent},
                           {"settling_time", loop.check.settling_time},
                           {"final_error", loop.check.final_error}}}});
      }
      p["loops"] = loops;
      p["rule"] = designed.rule;
      if (result.request.optimise) {
        p["rule_cost"] = designed.rule_cost;
        p["optimised_cost"] = designed.optimised_cost;
      }
    }
    points.push_back(p);
  }
  std::vector<std::string> states;
  for (const auto& x : plant.states())
    states.push_back(x.name);
  std::vector<std::string> inputs;
  for (const auto& u : plant.inputs())
    inputs.push_back(u.name);
  std::vector<std::string> disturbances;
  for (const auto& d : plant.disturbances())
    disturbances.push_back(d.name);
  std::vector<std::string> controlled;
  for (const std::size_t c : result.setup.problem.controlled)
    controlled.push_back(plant.states()[c].name);
  std::vector<std::string> manipulated;
  for (const std::size_t j : result.setup.problem.manipulated)
    manipulated.push_back(plant.inputs()[j].name);
  return {{"experiment", experiment.name()},
          {"controller", result.request.controller},
          {"table", result.request.table_name},
          {"rule", design::to_string(result.request.rule)},
          {"schedule_on", result.request.schedule_on},
          {"response", result.request.nonlinear_response ? "nonlinear" : "linear"},
          {"time_unit", plant.time_unit()},
          {"states", states},
          {"inputs", inputs},
          {"disturbances", disturbances},
          {"controlled", controlled},
          {"manipulated", manipulated},
          {"breakpoints", result.breakpoints},
          {"points", points}};
}

std::string local_designs_csv(const design::GainScheduleDesign& result) {
  std::string csv =
      csv_row({"setpoint", "measured", "input", "model", "gain", "time_constant", "dead_time",
               "fit_error", "tuning_dead_time", "kp", "tau_i", "tau_d", "check_overshoot_percent",
               "check_settling_time", "check_final_error", "rule", "note"});
  for (const auto& designed : result.points) {
    for (const auto& loop : designed.loops) {
      csv += csv_row(
          {fmt::format("{:.17g}", designed.point.targets[result.setup.scheduled]), loop.measured,
           loop.input, design::to_string(loop.model.kind), fmt::format("{:.10g}", loop.model.gain),
           fmt::format("{:.10g}", loop.model.time_constant),
           fmt::format("{:.10g}", loop.model.dead_time),
           fmt::format("{:.3g}", loop.model.fit_error), fmt::format("{:.10g}", loop.dead_time),
           fmt::format("{:.10g}", loop.written.kp), fmt::format("{:.10g}", loop.written.tau_i),
           fmt::format("{:.10g}", loop.written.tau_d),
           loop.check.ran ? fmt::format("{:.4g}", loop.check.overshoot_percent) : "",
           loop.check.ran ? fmt::format("{:.4g}", loop.check.settling_time) : "",
           loop.check.ran ? fmt::format("{:.3g}", loop.check.final_error) : "", designed.rule,
           loop.note + (loop.check.problem.empty() ? "" : " " + loop.check.problem)});
    }
  }
  return csv;
}

}  // namespace

namespace {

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
  write_file_atomically(path_inside(out, "operating_points.csv"),
                        operating_points_csv(plant, setup.problem, points));
  std::size_t found = 0;
  for (const auto& point : points)
    found += point.found() ? 1 : 0;
  if (found > 0) {
    std::string problem;
    const fs::path figure = path_inside(out, "operating_points.png");
    if (!run_gnuplot(path_inside(out, "operating_points.gp"),
                     operating_points_plot(plant, setup, points, figure.string()), {figure}, false,
                     problem)) {
      std::fprintf(stderr, "warning: %s\n", problem.c_str());
    }
  } else {
    // Nothing to draw; a figure of an earlier analysis (overwritten with --force) is not this one.
    for (const char* stale : {"operating_points.gp", "operating_points.png"})
      fs::remove(path_inside(out, stale));
  }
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

// operating_points.csv, local_designs.csv and report.json: what was computed, also when no
// point gave a usable design.
void write_design_files(const Experiment& experiment, const fs::path& out,
                        const design::GainScheduleDesign& result) {
  std::vector<design::OperatingPoint> points;
  for (const auto& designed : result.points)
    points.push_back(designed.point);
  write_file_atomically(path_inside(out, "operating_points.csv"),
                        operating_points_csv(experiment.plant(), result.setup.problem, points));
  write_file_atomically(path_inside(out, "local_designs.csv"), local_designs_csv(result));
  write_file_atomically(path_inside(out, "report.json"),
                        design_report(experiment, result).dump(2) + "\n");
}

}  // namespace

int design(const DesignOptions& options) {
  const auto experiment = Experiment::load(options.experiment);
  const design::DesignRequest request = make_request(options);
  check_table_name(*experiment, request.table_name, !options.name.empty());
  const fs::path out = options.out.empty() ? default_output_folder(experiment->name(),
                                                                   "design-" + request.table_name)
                                           : fs::path(options.out);
  const OutputClaim claim =
      prepare_output(out,
                     {"controller.yaml", "experiment.yaml", "operating_points.csv",
                      "local_designs.csv", "report.json"},
                     options.force);
  const design::GainScheduleDesign result = [&] {
    try {
      return design::design_gain_schedule(*experiment, request);
    } catch (const design::NoUsableDesign& failed) {
      // What was computed says why; a table of an earlier design (overwritten with --force)
      // would not belong to it.
      write_design_files(*experiment, out, failed.design());
      for (const char* stale : {"controller.yaml", "experiment.yaml"})
        fs::remove(path_inside(out, stale));
      throw ConfigError(
          fmt::format("{}\n(what was computed is in {}: local_designs.csv, "
                      "operating_points.csv, report.json)",
                      failed.what(), out.string()));
    }
  }();
  const Plant& plant = experiment->plant();

  std::string indented;
  for (const auto& line : split(result.table_yaml, '\n')) {
    if (!line.empty())
      indented += "  " + line + "\n";
  }
  const std::string header =
      fmt::format("# gainsched design {} --controller {} --schedule-on {} --grid {} --rule {}{}\n",
                  options.experiment, options.controller, options.schedule_on, options.grid,
                  design::to_string(request.rule),
                  request.tau_c ? fmt::format(" --tau-c {}", *request.tau_c) : std::string());
  write_file_atomically(path_inside(out, "controller.yaml"), header + "controllers:\n" + indented);
  const fs::path base = fs::relative(fs::absolute(options.experiment), fs::absolute(out));
  write_file_atomically(
      path_inside(out, "experiment.yaml"),
      fmt::format("{}include: {}\nname: {}_{}\ncontrollers:\n{}simulate: {{controller: {}}}\n"
                  "run: {{controllers: [{}]}}\n",
                  header, base.generic_string(), experiment->name(), request.table_name, indented,
                  request.table_name, request.table_name));
  write_design_files(*experiment, out, result);
  for (const auto& designed : result.points) {
    if (!designed.usable())
      report_problem(plant, result.setup, designed.point, designed.problem);
  }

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

}  // namespace gs::cli
