#include "gainsched/engine/design/gain_schedule_design.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/config.hpp"
#include "gainsched/engine/analysis/metrics.hpp"
#include "gainsched/engine/analysis/steady_state.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/error.hpp"
#include "gainsched/optimizer.hpp"
#include "gainsched/plugin_loader.hpp"
#include "training/checked_optimizer.hpp"

namespace gs::design {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using GainBounds = std::array<std::array<double, 2>, 3>;
/// Control steps of each closed-loop check before its setpoint step.
constexpr std::size_t kCheckLeadSteps = 10;

std::vector<std::string> loop_names(const std::vector<PidLoopSettings>& loops) {
  std::vector<std::string> names;
  for (const auto& loop : loops)
    names.push_back(loop.measured);
  return names;
}

/// The disturbances at step 0 of the experiment's first scenario (nominal without one).
std::vector<double> initial_disturbances(const Experiment& experiment) {
  std::vector<double> d = experiment.plant().nominal_disturbances();
  if (!experiment.scenarios().empty()) {
    const SubEpisode& first = experiment.scenarios().front().sub_episodes.front();
    for (std::size_t i = 0; i < d.size() && i < first.disturbances.size(); ++i)
      d[i] = first.disturbances[i].at(0);
  }
  return d;
}

std::vector<double> initial_state(const Experiment& experiment) {
  if (experiment.scenarios().empty())
    return experiment.plant().default_initial_state();
  return experiment.scenarios().front().sub_episodes.front().initial_state;
}

SteadyStateOptions forward_options(const Experiment& experiment) {
  SteadyStateOptions options;
  options.interval = experiment.loop().dt;
  options.max_time = 1e4 * experiment.loop().dt;
  options.tolerance = 1e-10;
  options.integrator = experiment.integrator();
  return options;
}

std::string number_list(const std::vector<double>& values) {
  std::string s = "[";
  for (std::size_t i = 0; i < values.size(); ++i)
    s += fmt::format("{}{}", i == 0 ? "" : ", ", values[i]);
  return s + "]";
}

/// The `settings:` of a gain_table with `columns[loop][gain]` over `breakpoints`, indented.
std::string table_settings(const OperatingPointSetup& setup, const std::string& schedule_on,
                           const std::vector<double>& breakpoints,
                           const std::vector<std::array<std::vector<double>, 3>>& columns,
                           const std::vector<GainBounds>& bounds, double derivative_sign,
                           const std::string& indent) {
  std::string s;
  s += fmt::format("{}schedule_on: {{setpoint: {}}}\n", indent, schedule_on);
  s += fmt::format("{}breakpoints: {}\n", indent, number_list(breakpoints));
  s += fmt::format("{}form: {}\n", indent,
                   setup.options.form == PidForm::velocity ? "velocity" : "position");
  s +=
      fmt::format("{}parameterisation: {}\n", indent, setup.normalised ? "normalised" : "physical");
  s += fmt::format("{}derivative_sign: {}\n", indent, derivative_sign);
  s += fmt::format("{}tau_i_offset: {}\n", indent, setup.options.tau_i_offset);
  s += fmt::format("{}loops:\n", indent);
  for (std::size_t l = 0; l < setup.loops.size(); ++l) {
    const PidLoopSettings& loop = setup.loops[l];
    const auto& b = bounds[l];
    s += fmt::format("{}  - measured: {}\n", indent, loop.measured);
    s += fmt::format("{}    input: {}\n", indent, loop.node["input"].as_string());
    s += fmt::format("{}    bounds: {{kp: [{}, {}], tau_i: [{}, {}], tau_d: [{}, {}]}}\n", indent,
                     b[0][0], b[0][1], b[1][0], b[1][1], b[2][0], b[2][1]);
    s += fmt::format("{}    table:\n", indent);
    for (std::size_t g = 0; g < kPidGainNames.size(); ++g) {
      s += fmt::format("{}      {}: {}\n", indent, kPidGainNames[g], number_list(columns[l][g]));
    }
  }
  return s;
}

/// The table's derivative_sign: +1 when the rule has a derivative term (the designed derivative
/// acts as the textbook's), else the reference controller's.
double table_derivative_sign(const OperatingPointSetup& setup, TuningRule rule) {
  return has_derivative(rule) ? 1.0 : setup.options.derivative_sign;
}

/// The rule's gains in the PID layer's conventions; `widened` (the table's bounds, from the
/// reference loop's) grown to hold them, so the table says what the rule designed.
PidGains to_table(const PidGains& designed, const PidOptions& options, const GainBounds& reference,
                  GainBounds& widened, std::string& note) {
  PidGains written{designed.kp, designed.tau_i - options.tau_i_offset, designed.tau_d};
  const double values[3] = {written.kp, written.tau_i, written.tau_d};
  for (std::size_t g = 0; g < 3; ++g) {
    const auto [low, high] = reference[g];
    if (values[g] < low || values[g] > high) {
      note += fmt::format(
          "{}{} = {:.6g} is outside the reference bounds [{:g}, {:g}], which the "
          "table widens",
          note.empty() ? "" : "; ", kPidGainNames[g], values[g], low, high);
    }
    widened[g][0] = std::min(widened[g][0], values[g]);
    widened[g][1] = std::max(widened[g][1], values[g]);
  }
  return written;
}

// A point's check: the nonlinear plant from the point's steady state and inputs, without noise
// or warm-up, kCheckLeadSteps at the point, then the scheduled setpoint steps by `step`.
struct PointCheck {
  LoopSettings loop;
  Scenario scenario;
};

PointCheck point_check(const Experiment& experiment, const GainScheduleDesign& design,
                       const DesignedPoint& designed, double step) {
  const OperatingPointSetup& setup = design.setup;
  PointCheck check{experiment.loop(), {}};
  check.loop.warmup_steps = 0;
  check.loop.initial_inputs = designed.point.inputs;
  check.loop.check_state_ranges = true;
  check.scenario.name = "design check";
  SubEpisode sub;
  sub.steps = kCheckLeadSteps + design.request.check_steps;
  sub.initial_state = designed.point.state;
  const double value = designed.point.targets[setup.scheduled];
  const auto& controlled = experiment.control_loop().controlled_states;
  for (const std::size_t state : controlled) {
    double at = designed.point.state[state];
    for (std::size_t l = 0; l < setup.problem.controlled.size(); ++l) {
      if (setup.problem.controlled[l] == state)
        at = designed.point.targets[l];
    }
    sub.setpoints.emplace_back(at);
  }
  const std::size_t scheduled_state = setup.problem.controlled[setup.scheduled];
  for (std::size_t i = 0; i < controlled.size(); ++i) {
    if (controlled[i] == scheduled_state)
      sub.setpoints[i] = StepSchedule({0, kCheckLeadSteps}, {value, value + step});
  }
  for (const double d : setup.problem.held.disturbances)
    sub.disturbances.emplace_back(d);
  check.scenario.sub_episodes.push_back(std::move(sub));
  return check;
}

std::vector<PidGains> written_gains(const DesignedPoint& designed) {
  std::vector<PidGains> gains;
  for (const auto& loop : designed.loops)
    gains.push_back(loop.written);
  return gains;
}

// The one-breakpoint table of `gains` (per loop, as the table writes them) at the point.
PluginPtr<Controller> point_table(const Experiment& experiment, const GainScheduleDesign& design,
                                  const DesignedPoint& designed,
                                  const std::vector<PidGains>& gains) {
  std::vector<std::array<std::vector<double>, 3>> columns;
  for (const auto& g : gains) {
    columns.push_back(
        {std::vector<double>{g.kp}, std::vector<double>{g.tau_i}, std::vector<double>{g.tau_d}});
  }
  const std::string text = table_settings(
      design.setup, design.request.schedule_on, {designed.point.targets[design.setup.scheduled]},
      columns, design.bounds, table_derivative_sign(design.setup, design.request.rule), "");
  const ConfigNode settings = ConfigNode::parse(text, "designed table");
  return experiment.loader().create_controller(
      "gain_table", ControllerArgs{settings, experiment.plant(), experiment.control_loop()});
}

LoopCheck check_point(const Experiment& experiment, const GainScheduleDesign& design,
                      const DesignedPoint& designed, double step) {
  LoopCheck check;
  check.step = step;
  try {
    const PointCheck setup = point_check(experiment, design, designed, step);
    const Plant& plant = experiment.plant();
    ClosedLoop closed(plant, setup.loop, experiment.integrator(),
                      point_table(experiment, design, designed, written_gains(designed)));
    Trajectory trajectory(closed.trajectory_columns());
    closed.run(setup.scenario, 0, false, &trajectory);
    const TrajectoryMetrics metrics =
        compute_metrics(trajectory, setup.loop, plant, setup.scenario);
    for (const StepMetrics& m : metrics.steps) {
      if (m.controlled == design.request.schedule_on && m.start_step == kCheckLeadSteps) {
        check.ran = true;
        check.overshoot_percent = m.overshoot_percent;
        check.settling_time = m.settling_time;
        check.final_error = m.final_error / step;
      }
    }
    if (!check.ran)
      check.problem = "the check's trajectory has no step segment";
  } catch (const std::exception& e) {
    check.problem = e.what();
  }
  return check;
}

// The cost of an integration that fails: far above any loop's, and finite for the optimizer.
constexpr double kFailedCheckCost = 1e6;

// "Optimise locally": the point's gains tuned on its check by the request's optimizer, from the
// rule's gains; the optimised gains replace the written ones when they cost less.
void optimise_point(const Experiment& experiment, const GainScheduleDesign& design,
                    DesignedPoint& designed, double step) {
  const LocalOptimisation& settings = *design.request.optimise;
  const PointCheck check = point_check(experiment, design, designed, step);
  const std::size_t loops = designed.loops.size();
  ParameterSpace space;
  for (std::size_t l = 0; l < loops; ++l) {
    for (std::size_t g = 0; g < kPidGainNames.size(); ++g) {
      space.names.push_back(fmt::format("{}_{}", kPidGainNames[g], designed.loops[l].measured));
      space.lower.push_back(design.bounds[l][g][0]);
      space.upper.push_back(design.bounds[l][g][1]);
    }
  }
  const auto to_gains = [loops](const Candidate& c) {
    std::vector<PidGains> gains(loops);
    for (std::size_t l = 0; l < loops; ++l)
      gains[l] = PidGains{c[3 * l], c[3 * l + 1], c[3 * l + 2]};
    return gains;
  };
  Candidate start;
  for (const auto& g : written_gains(designed)) {
    start.push_back(g.kp);
    start.push_back(g.tau_i);
    start.push_back(g.tau_d);
  }
  // The cost of each candidate on one closed loop whose table is replaced candidate by candidate.
  const auto cost = [&](const Candidate& candidate) {
    try {
      ClosedLoop closed(experiment.plant(), check.loop, experiment.integrator(),
                        point_table(experiment, design, designed, to_gains(candidate)));
      return closed.total_cost(check.scenario, 0, false);
    } catch (const IntegrationError&) {
      return kFailedCheckCost;
    }
  };
  designed.rule_cost = cost(start);
  PluginPtr<Optimizer> plugin;
  try {
    plugin = experiment.loader().create_optimizer(
        settings.optimizer,
        OptimizerArgs{ConfigNode::parse(settings.settings, "--optimise-settings")});
  } catch (const PluginFailure&) {
    throw;
  } catch (const PluginError& e) {
    throw ConfigError(fmt::format("--optimise {}: {}", settings.optimizer, e.what()));
  }
  detail::CheckedOptimizer optimizer(std::move(plugin), space, settings.evaluations, false, {start});
  optimizer.start(settings.seed);
  while (!optimizer.finished()) {
    const std::vector<Candidate> batch = optimizer.ask();
    std::vector<double> costs;
    for (const auto& candidate : batch)
      costs.push_back(cost(candidate));
    optimizer.tell(batch, costs);
  }
  designed.optimised_cost = optimizer.best_cost();
  designed.rule =
      fmt::format("{}, optimised by {}", to_string(design.request.rule), optimizer.name());
  if (designed.optimised_cost < designed.rule_cost) {
    const std::vector<PidGains> best = to_gains(optimizer.best_candidate());
    for (std::size_t l = 0; l < loops; ++l)
      designed.loops[l].written = best[l];
  } else {
    designed.optimised_cost = designed.rule_cost;
  }
}

}  // namespace

OperatingPointSetup operating_point_setup(const Experiment& experiment,
                                          const DesignRequest& request) {
  const Plant& plant = experiment.plant();
  const ControllerSpec& spec = experiment.controller_spec(request.controller);
  OperatingPointSetup setup;
  const auto loops_node = spec.settings.find("loops");
  if (!loops_node) {
    throw ConfigError(fmt::format(
        "--controller {}: its settings have no loops: (the pairing and PID conventions the "
        "design uses); name a pid, cirl or gain_table controller",
        request.controller));
  }
  setup.options = read_pid_options(spec.settings);
  if (auto p = spec.settings.find("parameterisation"))
    setup.normalised = p->as_string() == "normalised";
  const ControllerArgs args{spec.settings, plant, experiment.control_loop()};
  setup.loops = read_pid_loops(*loops_node, args, setup.options, PidBoundsRule::optional,
                               {"kp", "tau_i", "tau_d", "table"});

  bool scheduled_found = false;
  for (std::size_t l = 0; l < setup.loops.size(); ++l) {
    setup.problem.controlled.push_back(setup.loops[l].loop.state_index);
    setup.problem.manipulated.push_back(setup.loops[l].loop.input_index);
    if (setup.loops[l].measured == request.schedule_on) {
      setup.scheduled = l;
      scheduled_found = true;
    }
  }
  const auto names = loop_names(setup.loops);
  if (!scheduled_found) {
    throw ConfigError(
        fmt::format("--schedule-on {}: not a loop of controller '{}', whose loops control {}",
                    request.schedule_on, request.controller, fmt::join(names, ", ")));
  }
  for (const auto& [name, value] : request.at) {
    if (std::find(names.begin(), names.end(), name) == names.end() || name == request.schedule_on) {
      throw ConfigError(fmt::format(
          "--at {}={:g}: {} is not a loop of controller '{}' other than the scheduled {} (its "
          "loops control {})",
          name, value, name, request.controller, request.schedule_on, fmt::join(names, ", ")));
    }
  }
  if (request.grid.empty())
    throw ConfigError("--grid: expected at least one value of the scheduled setpoint");
  for (std::size_t i = 1; i < request.grid.size(); ++i) {
    if (!(request.grid[i - 1] < request.grid[i])) {
      throw ConfigError(fmt::format("--grid: values must increase strictly, found {:g} after {:g}",
                                    request.grid[i], request.grid[i - 1]));
    }
  }
  for (std::size_t l = 0; l < setup.loops.size(); ++l) {
    if (l == setup.scheduled) {
      setup.base_targets.push_back(request.grid.front());
      continue;
    }
    const auto it = request.at.find(setup.loops[l].measured);
    if (it == request.at.end()) {
      throw ConfigError(fmt::format(
          "--at {}=VALUE is needed: the operating points hold every controlled variable but the "
          "scheduled {} at a setpoint",
          setup.loops[l].measured, request.schedule_on));
    }
    setup.base_targets.push_back(it->second);
  }

  setup.problem.held.inputs = experiment.loop().initial_inputs;
  setup.problem.held.disturbances = initial_disturbances(experiment);
  setup.problem.held.parameters = experiment.loop().parameters;

  // The continuation starts where the plant rests with its nominal inputs, if it rests anywhere.
  OperatingConditions nominal = setup.problem.held;
  const auto nominal_inputs = plant.nominal_inputs();
  for (const std::size_t j : setup.problem.manipulated)
    nominal.inputs[j] = nominal_inputs[j];
  std::vector<double> guess = initial_state(experiment);
  SteadyStateSolver solver(plant, forward_options(experiment));
  const SteadyState rest = solver.solve(guess, nominal);
  if (rest.converged)
    guess = rest.state;
  std::vector<double> targets = setup.base_targets;
  targets[setup.scheduled] = guess[setup.problem.controlled[setup.scheduled]];
  setup.start = solve_operating_point(plant, setup.problem, targets, guess, nominal.inputs, {});
  if (!setup.start.found()) {
    throw Error(fmt::format("operating points: no starting point for the continuation: {}",
                            setup.start.problem));
  }
  return setup;
}

std::vector<OperatingPoint> operating_points(const Experiment& experiment,
                                             const DesignRequest& request) {
  const OperatingPointSetup setup = operating_point_setup(experiment, request);
  return continue_operating_points(experiment.plant(), setup.problem, setup.base_targets,
                                   setup.scheduled, request.grid, setup.start, {});
}

GainScheduleDesign design_gain_schedule(const Experiment& experiment,
                                        const DesignRequest& request) {
  const Plant& plant = experiment.plant();
  GainScheduleDesign design;
  design.request = request;
  design.setup = operating_point_setup(experiment, request);
  const OperatingPointSetup& setup = design.setup;
  const auto points = continue_operating_points(plant, setup.problem, setup.base_targets,
                                                setup.scheduled, request.grid, setup.start, {});
  const double dt = experiment.loop().dt;
  const std::size_t loops = setup.loops.size();
  const auto& delays = experiment.loop().input_delay;

  std::vector<std::array<std::vector<double>, 3>> columns(loops);
  for (const auto& loop : setup.loops)
    design.bounds.push_back(loop.bounds);
  for (std::size_t p = 0; p < points.size(); ++p) {
    DesignedPoint designed;
    designed.point = points[p];
    if (!designed.point.found()) {
      designed.problem = designed.point.problem;
      design.points.push_back(std::move(designed));
      continue;
    }
    OperatingConditions at = setup.problem.held;
    at.inputs = designed.point.inputs;
    designed.model = linearise(plant, designed.point.state, at);
    const auto size = static_cast<Eigen::Index>(loops);
    designed.steady_state_gain = Eigen::MatrixXd::Constant(size, size, kNaN);
    designed.integrating_rate = Eigen::MatrixXd::Constant(size, size, kNaN);
    std::vector<std::string> failures;
    for (std::size_t i = 0; i < loops; ++i) {
      for (std::size_t j = 0; j < loops; ++j) {
        try {
          const ProcessModel pair = fit_process_model(linear_step_response(
              designed.model, setup.problem.controlled[i], setup.problem.manipulated[j], 20 * dt));
          auto& target = pair.kind == ResponseKind::integrating ? designed.integrating_rate
                                                                : designed.steady_state_gain;
          target(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = pair.gain;
        } catch (const Error&) {
          // An unstable point: the loop design below says so.
        }
      }
    }
    for (std::size_t l = 0; l < loops; ++l) {
      LoopDesign loop;
      loop.measured = setup.loops[l].measured;
      loop.input = plant.inputs()[setup.problem.manipulated[l]].name;
      const std::size_t state = setup.problem.controlled[l];
      const std::size_t input = setup.problem.manipulated[l];
      try {
        UnitStepResponse response = linear_step_response(designed.model, state, input, 20 * dt);
        if (request.nonlinear_response) {
          const InputInfo& info = plant.inputs()[input];
          double step = 1e-3 * std::max(1.0, std::abs(at.inputs[input]));
          if (at.inputs[input] + step > info.upper)
            step = -step;
          response =
              nonlinear_step_response(plant, forward_options(experiment), designed.point.state, at,
                                      state, input, step, response.horizon, 2000);
        }
        loop.model = fit_process_model(response);
        const std::size_t delay = delays.empty() ? 0 : delays[input];
        loop.dead_time = loop.model.dead_time + static_cast<double>(delay) * dt + dt / 2.0;
        loop.designed = tune(loop.model, loop.dead_time, request.rule, request.tau_c);
        loop.written = to_table(loop.designed, setup.options, setup.loops[l].bounds,
                                design.bounds[l], loop.note);
      } catch (const Error& e) {
        loop.note = e.what();
        failures.push_back(fmt::format("loop {} <- {}: {}", loop.measured, loop.input, e.what()));
      }
      designed.loops.push_back(std::move(loop));
    }
    if (failures.empty()) {
      design.breakpoints.push_back(request.grid[p]);
    } else {
      designed.problem = fmt::format("a loop could not be tuned: {}", fmt::join(failures, "; "));
    }
    designed.rule = to_string(request.rule);
    design.points.push_back(std::move(designed));
  }
  if (design.breakpoints.empty()) {
    std::string why;
    for (std::size_t p = 0; p < design.points.size(); ++p)
      why += fmt::format("\n  {} = {:g}: {}", request.schedule_on, request.grid[p],
                         design.points[p].problem);
    throw NoUsableDesign(fmt::format("design: no grid point gave a usable local design:{}", why),
                         std::move(design));
  }
  // Each check steps the setpoint halfway (check_step) towards the next grid point, the last one
  // towards the previous point.
  for (std::size_t p = 0; p < design.points.size(); ++p) {
    DesignedPoint& designed = design.points[p];
    if (!designed.usable())
      continue;
    const auto& grid = request.grid;
    double spacing = 0.0;
    if (grid.size() == 1)
      spacing = std::max(1.0, std::abs(grid[0])) * 0.1;
    else
      spacing = p + 1 < grid.size() ? grid[p + 1] - grid[p] : grid[p - 1] - grid[p];
    if (request.optimise)
      optimise_point(experiment, design, designed, request.check_step * spacing);
    designed.loops[setup.scheduled].check =
        check_point(experiment, design, designed, request.check_step * spacing);
    for (std::size_t l = 0; l < loops; ++l) {
      columns[l][0].push_back(designed.loops[l].written.kp);
      columns[l][1].push_back(designed.loops[l].written.tau_i);
      columns[l][2].push_back(designed.loops[l].written.tau_d);
    }
  }
  const std::string table =
      table_settings(setup, request.schedule_on, design.breakpoints, columns, design.bounds,
                     table_derivative_sign(setup, request.rule), "    ");
  design.table_yaml = fmt::format(
      "{}:\n  description: {} gain table on {}, designed from the model by gainsched design "
      "(pairing and conventions of '{}')\n  plugin: gain_table\n  settings:\n{}",
      request.table_name, to_string(request.rule), request.schedule_on, request.controller, table);
  return design;
}

}  // namespace gs::design
