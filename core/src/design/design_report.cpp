#include "gainsched/engine/design/design_report.hpp"

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "gainsched/csv.hpp"
#include "gainsched/engine/design/linear_analysis.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/study/plots.hpp"
#include "gainsched/pid_law.hpp"
#include "gainsched/plant.hpp"

namespace gs::design {

namespace fs = std::filesystem;

namespace {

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

nlohmann::json verdicts_json(const GainScheduleDesign& result) {
  const VerdictThresholds& t = result.request.thresholds;
  const double values[] = {t.overshoot_warning,    t.overshoot_failed,  t.final_error_warning,
                           t.final_error_failed,   t.fit_error_warning, t.fit_error_failed,
                           t.gain_fraction_warning};
  nlohmann::json thresholds = nlohmann::json::object();
  for (std::size_t i = 0; i < verdict_threshold_names().size(); ++i)
    thresholds[verdict_threshold_names()[i]] = values[i];
  return {{"passed", result.verdicts[0]},
          {"warning", result.verdicts[1]},
          {"failed", result.verdicts[2]},
          {"thresholds", thresholds}};
}

// The verdicts as comment lines: the table's YAML has no place for them, and whoever pastes or
// includes it should see them.
std::string verdict_comments(const GainScheduleDesign& result) {
  std::string s = fmt::format("# verdicts: {} passed, {} warning, {} failed\n", result.verdicts[0],
                              result.verdicts[1], result.verdicts[2]);
  for (const auto& designed : result.points) {
    if (!designed.usable())
      continue;
    s += fmt::format("#   {} = {:g}: {}", result.request.schedule_on,
                     designed.point.targets[result.setup.scheduled], to_string(designed.verdict));
    for (std::size_t i = 0; i < designed.reasons.size(); ++i)
      s += fmt::format("{}{}", i == 0 ? ": " : "; ", designed.reasons[i]);
    s += "\n";
  }
  return s;
}

nlohmann::json report(const Experiment& experiment, const GainScheduleDesign& result) {
  const Plant& plant = experiment.plant();
  nlohmann::json points = nlohmann::json::array();
  for (const auto& designed : result.points) {
    const auto& point = designed.point;
    nlohmann::json p = {{"setpoints", point.targets},
                        {"status", to_string(point.status)},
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
                          {{"kind", to_string(loop.model.kind)},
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
                           {"final_error", loop.check.final_error},
                           {"steps", loop.check.steps}}}});
      }
      p["loops"] = loops;
      p["margins"] = margins_json(analyse_designed_point(experiment, result, designed));
      p["rule"] = designed.rule;
      if (result.request.optimise) {
        p["rule_cost"] = designed.rule_cost;
        p["optimised_cost"] = designed.optimised_cost;
        p["optimise_seed"] = designed.optimise_seed;
      }
      if (designed.usable()) {
        p["verdict"] = to_string(designed.verdict);
        p["verdict_reasons"] = designed.reasons;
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
  // design linearises the nominal model (plant.parameters), whatever a scenario simulates.
  nlohmann::json model_parameters = nlohmann::json::object();
  for (std::size_t i = 0; i < plant.parameter_count(); ++i)
    model_parameters[plant.parameters()[i].name] = result.setup.problem.held.parameters[i];
  return {{"experiment", experiment.name()},
          {"controller", result.request.controller},
          {"model", "nominal"},
          {"model_parameters", model_parameters},
          {"table", result.request.table_name},
          {"rule", to_string(result.request.rule)},
          {"schedule_on", result.request.schedule_on},
          {"response", result.request.nonlinear_response ? "nonlinear" : "linear"},
          {"time_unit", plant.time_unit()},
          {"states", states},
          {"inputs", inputs},
          {"disturbances", disturbances},
          {"controlled", controlled},
          {"manipulated", manipulated},
          {"breakpoints", result.breakpoints},
          {"verdicts", verdicts_json(result)},
          {"constraint_warnings", result.constraint_warnings},
          {"points", points}};
}

}  // namespace

std::string operating_points_csv(const Plant& plant, const OperatingPointProblem& problem,
                                 const std::vector<OperatingPoint>& points) {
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
    row.emplace_back(to_string(point.status));
    row.push_back(fmt::format("{:.3g}", point.residual));
    row.push_back(fmt::format("{}", point.iterations));
    row.push_back(fmt::format("{:.3g}", point.reciprocal_condition));
    row.push_back(point.problem);
    csv += csv_row(row);
  }
  return csv;
}

std::string operating_points_plot(const Plant& plant, const OperatingPointSetup& setup,
                                  const std::vector<OperatingPoint>& points,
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
  // noenhanced: a name's _ is no subscript.
  s += fmt::format("set terminal pngcairo noenhanced size 800,{}\nset output \"{}\"\n",
                   280 * panels + 60, figure);
  s += fmt::format(
      "set multiplot layout {},1 title \"operating points: the inputs at each {} "
      "setpoint\"\n",
      panels, x_name);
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

std::string local_designs_csv(const GainScheduleDesign& result) {
  std::string csv =
      csv_row({"setpoint", "measured", "input", "model", "gain", "time_constant", "dead_time",
               "fit_error", "tuning_dead_time", "kp", "tau_i", "tau_d", "check_overshoot_percent",
               "check_settling_time", "check_final_error", "rule", "note"});
  for (const auto& designed : result.points) {
    for (const auto& loop : designed.loops) {
      csv += csv_row(
          {fmt::format("{:.17g}", designed.point.targets[result.setup.scheduled]), loop.measured,
           loop.input, to_string(loop.model.kind), fmt::format("{:.10g}", loop.model.gain),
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

std::string design_report_json(const Experiment& experiment, const GainScheduleDesign& result) {
  return report(experiment, result).dump(2) + "\n";
}

std::string write_operating_points(const Plant& plant, const OperatingPointSetup& setup,
                                   const std::vector<OperatingPoint>& points, const fs::path& out) {
  write_file_atomically(path_inside(out, "operating_points.csv"),
                        operating_points_csv(plant, setup.problem, points));
  bool found = false;
  for (const auto& point : points)
    found = found || point.found();
  if (!found) {
    // Nothing to draw; a figure of an earlier analysis (overwritten with --force) is not this one.
    for (const char* stale : {"operating_points.gp", "operating_points.png"})
      fs::remove(path_inside(out, stale));
    return "";
  }
  std::string problem;
  const fs::path figure = path_inside(out, "operating_points.png");
  if (!run_gnuplot(path_inside(out, "operating_points.gp"),
                   operating_points_plot(plant, setup, points, figure.string()), {figure}, false,
                   problem)) {
    return problem;
  }
  return "";
}

void write_design_report(const Experiment& experiment, const GainScheduleDesign& result,
                         const fs::path& out) {
  std::vector<OperatingPoint> points;
  for (const auto& designed : result.points)
    points.push_back(designed.point);
  write_file_atomically(path_inside(out, "operating_points.csv"),
                        operating_points_csv(experiment.plant(), result.setup.problem, points));
  write_file_atomically(path_inside(out, "local_designs.csv"), local_designs_csv(result));
  write_file_atomically(path_inside(out, "report.json"), design_report_json(experiment, result));
  write_file_atomically(path_inside(out, "margins.csv"), design_margins_csv(experiment, result));
}

void write_designed_table(const Experiment& experiment, const fs::path& experiment_file,
                          const GainScheduleDesign& result, const std::string& header,
                          const fs::path& out) {
  std::string indented;
  std::size_t begin = 0;
  while (begin < result.table_yaml.size()) {
    std::size_t end = result.table_yaml.find('\n', begin);
    if (end == std::string::npos)
      end = result.table_yaml.size();
    if (end > begin)
      indented += fmt::format("  {}\n", result.table_yaml.substr(begin, end - begin));
    begin = end + 1;
  }
  write_file_atomically(path_inside(out, "controller.yaml"),
                        header + verdict_comments(result) + "controllers:\n" + indented);
  const fs::path base = fs::relative(fs::absolute(experiment_file), fs::absolute(out));
  const std::string& table = result.request.table_name;
  write_file_atomically(
      path_inside(out, "experiment.yaml"),
      fmt::format("{}include: {}\nname: {}_{}\ncontrollers:\n{}simulate: {{controller: {}}}\n"
                  "run: {{controllers: [{}]}}\n",
                  header, base.generic_string(), experiment.name(), table, indented, table, table));
}

void remove_designed_table(const fs::path& out) {
  for (const char* stale : {"controller.yaml", "experiment.yaml"})
    fs::remove(path_inside(out, stale));
}

}  // namespace gs::design
