#include "gainsched/engine/design/linear_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/csv.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/engine/study/plots.hpp"
#include "gainsched/error.hpp"
#include "gainsched/pid_settings.hpp"

namespace gs::design {

namespace fs = std::filesystem;

namespace {

nlohmann::json finite_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

std::string number(double value) {
  return std::isfinite(value) ? fmt::format("{:.10g}", value)
                              : std::string(std::isnan(value) ? "nan" : "inf");
}

/// The gains the controller uses at `point`: one control step from the point's steady state,
/// read from its signals kp_<measured>, tau_i_<measured>, tau_d_<measured>.
std::vector<PidGains> controller_gains(const Experiment& experiment, const std::string& controller,
                                       const OperatingPointSetup& setup,
                                       const OperatingPoint& point) {
  LoopSettings loop = experiment.loop();
  loop.warmup_steps = 0;
  loop.initial_inputs = point.inputs;
  Scenario scenario;
  scenario.name = "linear analysis";
  SubEpisode sub;
  sub.steps = 1;
  sub.initial_state = point.state;
  for (const std::size_t state : experiment.control_loop().controlled_states) {
    double at = point.state[state];
    for (std::size_t l = 0; l < setup.problem.controlled.size(); ++l) {
      if (setup.problem.controlled[l] == state)
        at = point.targets[l];
    }
    sub.setpoints.emplace_back(at);
  }
  for (const double d : setup.problem.held.disturbances)
    sub.disturbances.emplace_back(d);
  scenario.sub_episodes.push_back(std::move(sub));
  ClosedLoop closed(experiment.plant(), loop, experiment.integrator(),
                    experiment.create_controller(controller));
  Trajectory trajectory(closed.trajectory_columns());
  closed.run(scenario, 0, false, &trajectory);
  std::vector<PidGains> gains;
  for (const auto& l : setup.loops) {
    double values[3] = {0.0, 0.0, 0.0};
    for (std::size_t g = 0; g < kPidGainNames.size(); ++g) {
      const std::string name = fmt::format("{}_{}", kPidGainNames[g], l.measured);
      const auto& columns = trajectory.columns();
      if (std::find(columns.begin(), columns.end(), name) == columns.end()) {
        throw ConfigError(fmt::format(
            "--controller {}: reports no signal '{}' (a PID-type controller reports the gains "
            "it uses as kp_<measured>, tau_i_<measured>, tau_d_<measured>)",
            controller, name));
      }
      values[g] = trajectory.at(0, trajectory.column(name));
    }
    gains.push_back({values[0], values[1], values[2]});
  }
  return gains;
}

std::string datablock_name(std::size_t curve, std::size_t loop) {
  return fmt::format("$c{}_{}", curve, loop);
}

/// `label`, then the loop's "measured <- input" when it has one, escaped for gnuplot.
std::string plot_title(const std::string& label, const LoopLinearAnalysis& loop) {
  std::string s = label;
  if (!loop.measured.empty())
    s += (s.empty() ? "" : " ") + loop.measured + " <- " + loop.input;
  // gnuplot's enhanced text would turn _ into subscripts.
  std::string escaped;
  for (const char c : s) {
    if (c == '_' || c == '^' || c == '"' || c == '\\' || c == '@' || c == '&' || c == '{' ||
        c == '}')
      escaped += "\\\\";
    escaped += c;
  }
  return escaped;
}

}  // namespace

std::vector<LoopLinearAnalysis> analyse_loops(const Experiment& experiment,
                                              const OperatingPointSetup& setup,
                                              const LinearModel& model,
                                              const std::vector<PidGains>& gains,
                                              const PidOptions& options) {
  const Plant& plant = experiment.plant();
  const double dt = experiment.loop().dt;
  const auto& delays = experiment.loop().input_delay;
  std::vector<LoopLinearAnalysis> loops;
  for (std::size_t l = 0; l < setup.loops.size(); ++l) {
    LoopLinearAnalysis loop;
    const std::size_t state = setup.problem.controlled[l];
    const std::size_t input = setup.problem.manipulated[l];
    loop.measured = setup.loops[l].measured;
    loop.input = plant.inputs()[input].name;
    loop.gains = gains[l];
    loop.options = options;
    loop.input_delay_steps = delays.empty() ? 0 : delays[input];
    loop.dt = dt;
    Eigen::RowVectorXd c = Eigen::RowVectorXd::Zero(model.a.rows());
    c(static_cast<Eigen::Index>(state)) = 1.0;
    const SampledPlant sampled =
        sample_plant(model.a, model.b.col(static_cast<Eigen::Index>(input)), c,
                     static_cast<double>(loop.input_delay_steps) * dt, dt);
    loop.analysis = analyse_loop(sampled, discrete_pid(loop.gains, options, dt));
    loops.push_back(std::move(loop));
  }
  return loops;
}

std::vector<LoopLinearAnalysis> analyse_designed_point(const Experiment& experiment,
                                                       const GainScheduleDesign& design,
                                                       const DesignedPoint& point) {
  if (!point.usable())
    return {};
  PidOptions options = design.setup.options;
  // The table's derivative sign (gain_schedule_design.cpp): +1 for a rule with a derivative.
  if (has_derivative(design.request.rule))
    options.derivative_sign = 1.0;
  std::vector<PidGains> gains;
  for (const auto& loop : point.loops)
    gains.push_back(loop.written);
  return analyse_loops(experiment, design.setup, point.model, gains, options);
}

nlohmann::json margins_json(const std::vector<LoopLinearAnalysis>& loops) {
  nlohmann::json result = nlohmann::json::array();
  for (const auto& loop : loops) {
    const LoopMargins& m = loop.analysis.margins;
    const double dt = loop.dt;
    result.push_back(
        {{"measured", loop.measured},
         {"input", loop.input},
         {"gains",
          {{"kp", loop.gains.kp}, {"tau_i", loop.gains.tau_i}, {"tau_d", loop.gains.tau_d}}},
         {"derivative_sign", loop.options.derivative_sign},
         {"tau_i_offset", loop.options.tau_i_offset},
         {"input_delay_steps", loop.input_delay_steps},
         {"gain_margin", finite_or_null(m.gain_margin)},
         {"gain_margin_db", finite_or_null(20.0 * std::log10(m.gain_margin))},
         {"phase_crossover_frequency", finite_or_null(m.phase_crossover)},
         {"phase_margin_deg", finite_or_null(m.phase_margin_deg)},
         {"gain_crossover_frequency", finite_or_null(m.gain_crossover)},
         {"delay_margin", finite_or_null(m.delay_margin)},
         {"delay_margin_steps", finite_or_null(m.delay_margin / dt)},
         {"sensitivity_peak", finite_or_null(m.sensitivity_peak)},
         {"sensitivity_peak_frequency", finite_or_null(m.sensitivity_peak_frequency)},
         {"closed_loop_spectral_radius", m.spectral_radius},
         {"closed_loop_stable", m.closed_loop_stable}});
  }
  return result;
}

std::string margins_csv_header(const std::vector<std::string>& leading_names) {
  std::vector<std::string> header = leading_names;
  for (const char* column :
       {"measured", "input", "kp", "tau_i", "tau_d", "gain_margin", "gain_margin_db",
        "phase_crossover_frequency", "phase_margin_deg", "gain_crossover_frequency", "delay_margin",
        "delay_margin_steps", "sensitivity_peak", "sensitivity_peak_frequency",
        "closed_loop_spectral_radius", "closed_loop_stable"})
    header.emplace_back(column);
  return csv_row(header);
}

std::string margins_csv_rows(const std::vector<std::string>& leading,
                             const std::vector<LoopLinearAnalysis>& loops) {
  std::string csv;
  for (const auto& loop : loops) {
    const LoopMargins& m = loop.analysis.margins;
    const double dt = loop.dt;
    std::vector<std::string> row = leading;
    for (const std::string& cell :
         {loop.measured, loop.input, number(loop.gains.kp), number(loop.gains.tau_i),
          number(loop.gains.tau_d), number(m.gain_margin), number(20.0 * std::log10(m.gain_margin)),
          number(m.phase_crossover), number(m.phase_margin_deg), number(m.gain_crossover),
          number(m.delay_margin), number(m.delay_margin / dt), number(m.sensitivity_peak),
          number(m.sensitivity_peak_frequency), number(m.spectral_radius),
          std::string(m.closed_loop_stable ? "1" : "0")})
      row.push_back(cell);
    csv += csv_row(row);
  }
  return csv;
}

std::string design_margins_csv(const Experiment& experiment, const GainScheduleDesign& design) {
  std::string csv = margins_csv_header({design.request.schedule_on + "_sp"});
  for (const auto& point : design.points) {
    csv += margins_csv_rows({fmt::format("{:.12g}", point.point.targets[design.setup.scheduled])},
                            analyse_designed_point(experiment, design, point));
  }
  return csv;
}

std::vector<fs::path> write_linear_plots(const std::vector<std::string>& labels,
                                         const std::vector<std::vector<LoopLinearAnalysis>>& curves,
                                         const std::string& time_unit, const fs::path& out,
                                         std::string& problem) {
  std::string bode_data, step_data;
  const std::size_t loops = curves.empty() ? 0 : curves.front().size();
  for (std::size_t c = 0; c < curves.size(); ++c) {
    for (std::size_t l = 0; l < curves[c].size(); ++l) {
      const LoopAnalysis& a = curves[c][l].analysis;
      const std::string name = datablock_name(c, l);
      bode_data += name + "_f << EOD\n";
      for (const auto& p : a.bode)
        bode_data +=
            fmt::format("{:.10g} {:.10g} {:.10g}\n", p.frequency, p.magnitude, p.phase_deg);
      bode_data += "EOD\n";
      step_data += name + "_t << EOD\n";
      for (std::size_t k = 0; k < a.time.size(); ++k) {
        step_data +=
            fmt::format("{:.10g} {:.10g} {:.10g} {:.10g}\n", a.time[k], a.open_loop_step[k],
                        a.closed_loop_step[k], a.closed_loop_input[k]);
      }
      step_data += "EOD\n";
    }
  }
  // One column of panels per loop, one curve per entry of `curves` in each.
  const auto panel = [&](std::size_t l, const std::string& suffix, const std::string& using_,
                         bool titled) {
    std::string s = titled ? fmt::format("set title \"{}\"\n", plot_title("", curves[0][l]))
                           : std::string("unset title\n");
    std::vector<std::string> parts;
    for (std::size_t c = 0; c < curves.size(); ++c) {
      if (l < curves[c].size()) {
        parts.push_back(
            fmt::format("{}{} using {} with lines title \"{}\"", datablock_name(c, l), suffix,
                        using_, plot_title(labels[c].empty() ? "linear model" : labels[c], {})));
      }
    }
    return s + "plot " + fmt::format("{}", fmt::join(parts, ", \\\n     ")) + "\n";
  };
  const std::string unit = time_unit.empty() ? "" : " [" + time_unit + "]";
  const std::string per = time_unit.empty() ? "rad per time unit" : "rad/" + time_unit;
  const std::size_t width = 520 * std::max<std::size_t>(loops, 1) + 200;
  const fs::path bode = path_inside(out, "bode.png");
  std::string b = bode_data;
  b += fmt::format("set terminal pngcairo size {},800\nset output \"{}\"\n", width, bode.string());
  b += fmt::format(
      "set multiplot layout 2,{} title \"loop transfer function L = C G, sampled (the other loops "
      "open)\"\n",
      std::max<std::size_t>(loops, 1));
  b += "set logscale x\nset grid\nset key top right font \",8\"\n";
  b += fmt::format("set xlabel \"frequency [{}]\"\n", per);
  b += "set logscale y\nset ylabel \"|L|\"\n";
  for (std::size_t l = 0; l < loops; ++l)
    b += panel(l, "_f", "1:2", true);
  b += "unset logscale y\nset ylabel \"phase of L [deg]\"\n";
  for (std::size_t l = 0; l < loops; ++l)
    b += panel(l, "_f", "1:3", false);
  b += "unset multiplot\n";
  const fs::path steps = path_inside(out, "step_responses.png");
  std::string s = step_data;
  s +=
      fmt::format("set terminal pngcairo size {},1000\nset output \"{}\"\n", width, steps.string());
  s += fmt::format(
      "set multiplot layout 3,{} title \"unit steps of the linearised plant and loops\"\n",
      std::max<std::size_t>(loops, 1));
  s += fmt::format("set grid\nset key bottom right font \",8\"\nset xlabel \"time{}\"\n", unit);
  s += "set ylabel \"plant: output per unit input\"\n";
  for (std::size_t l = 0; l < loops; ++l)
    s += panel(l, "_t", "1:2", true);
  s += "set ylabel \"closed loop: output per unit setpoint\"\n";
  for (std::size_t l = 0; l < loops; ++l)
    s += panel(l, "_t", "1:3", false);
  s += "set ylabel \"closed loop: input per unit setpoint\"\n";
  for (std::size_t l = 0; l < loops; ++l)
    s += panel(l, "_t", "1:4", false);
  s += "unset multiplot\n";
  if (!run_gnuplot(path_inside(out, "bode.gp"), b, {bode}, false, problem))
    return {};
  if (!run_gnuplot(path_inside(out, "step_responses.gp"), s, {steps}, false, problem))
    return {bode};
  return {bode, steps};
}

ControllerLinearAnalysis analyse_controller_at(const Experiment& experiment,
                                               const std::string& controller,
                                               const std::map<std::string, double>& at) {
  const ControllerSpec& spec = experiment.controller_spec(controller);
  const auto loops = spec.settings.find("loops");
  if (!loops || !loops->is_sequence() || loops->size() == 0) {
    throw ConfigError(
        fmt::format("--controller {}: its settings have no loops: (analyze linear needs a PID-type "
                    "controller: pid, gain_table, cirl)",
                    controller));
  }
  std::vector<std::string> names;
  for (std::size_t i = 0; i < loops->size(); ++i) {
    if (const auto measured = loops->at(i).find("measured"); measured && measured->is_scalar())
      names.push_back(measured->as_string());
  }
  DesignRequest request;
  request.controller = controller;
  request.schedule_on = names.empty() ? std::string() : names.front();
  for (const auto& name : names) {
    const auto it = at.find(name);
    if (it == at.end()) {
      throw ConfigError(fmt::format(
          "--at {}=VALUE is needed: the operating point holds every controlled variable of "
          "controller '{}' ({}) at a value",
          name, controller, fmt::join(names, ", ")));
    }
    if (name == request.schedule_on)
      request.grid = {it->second};
    else
      request.at[name] = it->second;
  }
  for (const auto& [name, value] : at) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      throw ConfigError(fmt::format("--at {}={:g}: not a loop of controller '{}' (its loops: {})",
                                    name, value, controller, fmt::join(names, ", ")));
    }
  }
  ControllerLinearAnalysis result;
  result.controller = controller;
  result.setup = operating_point_setup(experiment, request);
  const Plant& plant = experiment.plant();
  result.point =
      continue_operating_points(plant, result.setup.problem, result.setup.base_targets,
                                result.setup.scheduled, request.grid, result.setup.start, {})
          .front();
  if (!result.point.found()) {
    std::vector<std::string> where;
    for (std::size_t l = 0; l < names.size(); ++l)
      where.push_back(fmt::format("{} = {:g}", names[l], result.point.targets[l]));
    throw ConfigError(fmt::format("analyze linear: no operating point at {}: {}",
                                  fmt::join(where, ", "), result.point.problem));
  }
  OperatingConditions conditions = result.setup.problem.held;
  conditions.inputs = result.point.inputs;
  result.model = linearise(plant, result.point.state, conditions);
  const std::vector<PidGains> gains =
      controller_gains(experiment, controller, result.setup, result.point);
  result.loops = analyse_loops(experiment, result.setup, result.model, gains, result.setup.options);
  return result;
}

std::string controller_linear_json(const Experiment& experiment,
                                   const ControllerLinearAnalysis& analysis) {
  const Plant& plant = experiment.plant();
  nlohmann::json setpoints, inputs, state;
  for (std::size_t l = 0; l < analysis.setup.loops.size(); ++l)
    setpoints[analysis.setup.loops[l].measured] = analysis.point.targets[l];
  for (std::size_t i = 0; i < plant.input_count(); ++i)
    inputs[plant.inputs()[i].name] = analysis.point.inputs[i];
  for (std::size_t i = 0; i < plant.state_count(); ++i)
    state[plant.states()[i].name] = analysis.point.state[i];
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& loop : analysis.loops) {
    steps.push_back({{"measured", loop.measured},
                     {"input", loop.input},
                     {"time", loop.analysis.time},
                     {"plant_step", loop.analysis.open_loop_step},
                     {"closed_loop_output", loop.analysis.closed_loop_step},
                     {"closed_loop_input", loop.analysis.closed_loop_input}});
  }
  const nlohmann::json result{
      {"experiment", experiment.name()},
      {"controller", analysis.controller},
      {"dt", experiment.loop().dt},
      {"time_unit", std::string(plant.time_unit())},
      {"operating_point", {{"setpoints", setpoints}, {"inputs", inputs}, {"state", state}}},
      {"margins", margins_json(analysis.loops)},
      {"step_responses", steps}};
  return result.dump(2) + "\n";
}

}  // namespace gs::design
