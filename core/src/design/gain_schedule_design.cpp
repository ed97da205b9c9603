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
#include "gainsched/engine/design/operating_point_constraints.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/error.hpp"
#include "gainsched/optimizer.hpp"
#include "gainsched/plugin_loader.hpp"
#include "gainsched/random.hpp"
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
                       const DesignedPoint& designed, double step, std::size_t window) {
  const OperatingPointSetup& setup = design.setup;
  PointCheck check{experiment.loop(), {}};
  check.loop.warmup_steps = 0;
  check.loop.initial_inputs = designed.point.inputs;
  check.loop.check_state_ranges = true;
  check.scenario.name = "design check";
  SubEpisode sub;
  sub.steps = kCheckLeadSteps + window;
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
                      const DesignedPoint& designed, double step, std::size_t window) {
  LoopCheck check;
  check.step = step;
  check.steps = window;
  try {
    const PointCheck setup = point_check(experiment, design, designed, step, window);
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

// The optimizer's settings: the request's, or, when it gives none, a population scaled with the
// number of gains for the plugins that have one (DE's popsize already counts per parameter).
std::string optimiser_settings(const LocalOptimisation& settings, std::size_t gains) {
  const bool given = settings.settings.find_first_not_of(" {}\t\n") != std::string::npos;
  if (given)
    return settings.settings;
  if (settings.optimizer == "de")
    return fmt::format("{{popsize: {}}}", kPopulationPerGain);
  if (settings.optimizer == "pso") {
    const std::size_t members = kPopulationPerGain * gains;
    return fmt::format("{{random_candidates: {}, particles: {}}}", members, members);
  }
  return settings.settings;
}

// "Optimise locally": the point's gains tuned on its check by the request's optimizer, from the
// rule's gains, with its own seed; the optimised gains replace the written ones when their check
// costs less. `previous` (the neighbouring breakpoint's final gains, empty for the first) is what
// the smoothness term pulls towards.
void optimise_point(const Experiment& experiment, const GainScheduleDesign& design,
                    DesignedPoint& designed, double step, std::size_t window, std::size_t index,
                    const std::vector<PidGains>& previous) {
  const LocalOptimisation& settings = *design.request.optimise;
  const PointCheck check = point_check(experiment, design, designed, step, window);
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
  // Squared relative jumps from the previous breakpoint's gains (relative to the previous gain,
  // at least 1 % of its bound's width), in units of the rule's cost at this point: weight 1
  // makes doubling one gain cost as much as the rule's check.
  const auto roughness = [&](const Candidate& candidate) {
    double sum = 0.0;
    for (std::size_t l = 0; l < previous.size() && l < loops; ++l) {
      const double before[3] = {previous[l].kp, previous[l].tau_i, previous[l].tau_d};
      for (std::size_t g = 0; g < 3; ++g) {
        const double scale =
            std::max(std::abs(before[g]), 0.01 * (design.bounds[l][g][1] - design.bounds[l][g][0]));
        if (scale > 0.0) {
          const double jump = (candidate[3 * l + g] - before[g]) / scale;
          sum += jump * jump;
        }
      }
    }
    return sum;
  };
  const auto search_cost = [&](const Candidate& candidate) {
    const double c = cost(candidate);
    return settings.smoothness > 0.0
               ? c + settings.smoothness * designed.rule_cost * roughness(candidate)
               : c;
  };
  const std::size_t evaluations =
      settings.evaluations > 0 ? settings.evaluations : kEvaluationsPerGain * space.names.size();
  designed.optimise_seed = derive_seed(settings.seed, {static_cast<std::uint64_t>(index)});
  PluginPtr<Optimizer> plugin;
  try {
    plugin = experiment.loader().create_optimizer(
        settings.optimizer,
        OptimizerArgs{ConfigNode::parse(optimiser_settings(settings, space.names.size()),
                                        "--optimise-settings")});
  } catch (const PluginFailure&) {
    throw;
  } catch (const PluginError& e) {
    throw ConfigError(fmt::format("--optimise {}: {}", settings.optimizer, e.what()));
  }
  detail::CheckedOptimizer optimizer(std::move(plugin), space, evaluations, false, {start});
  optimizer.start(designed.optimise_seed);
  while (!optimizer.finished()) {
    const std::vector<Candidate> batch = optimizer.ask();
    std::vector<double> costs;
    for (const auto& candidate : batch)
      costs.push_back(search_cost(candidate));
    optimizer.tell(batch, costs);
  }
  // With the smoothness term the best candidate is judged again on the check alone: the table
  // never gets gains whose check costs more than the rule's.
  designed.optimised_cost =
      settings.smoothness > 0.0 ? cost(optimizer.best_candidate()) : optimizer.best_cost();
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

// The scheduled loop's local gain (the integrating rate when it integrates).
double scheduled_gain(const GainScheduleDesign& design, const DesignedPoint& designed) {
  return designed.loops[design.setup.scheduled].model.gain;
}

std::string threshold_text(double value) {
  return fmt::format("{:g}", value);
}

// Each usable point's verdict: the worst of its check's, its loops' fits' and its local gain's.
void judge_points(GainScheduleDesign& design) {
  const VerdictThresholds& t = design.request.thresholds;
  const std::string& on = design.request.schedule_on;
  double largest_gain = 0.0;
  for (const auto& designed : design.points) {
    if (designed.usable())
      largest_gain = std::max(largest_gain, std::abs(scheduled_gain(design, designed)));
  }
  const DesignedPoint* before = nullptr;
  for (std::size_t p = 0; p < design.points.size(); ++p) {
    DesignedPoint& designed = design.points[p];
    if (!designed.usable())
      continue;
    const auto flag = [&designed](Verdict verdict, std::string reason) {
      designed.verdict = std::max(designed.verdict, verdict);
      designed.reasons.push_back(std::move(reason));
    };
    const auto judge = [&](double value, double warning, double failed, const std::string& what,
                           const std::string& unit) {
      if (value > failed)
        flag(Verdict::failed,
             fmt::format("{} {:.3g}{} > {}{}", what, value, unit, threshold_text(failed), unit));
      else if (value > warning)
        flag(Verdict::warning,
             fmt::format("{} {:.3g}{} > {}{}", what, value, unit, threshold_text(warning), unit));
    };
    for (const auto& loop : designed.loops) {
      judge(loop.model.fit_error, t.fit_error_warning, t.fit_error_failed,
            fmt::format("loop {} <- {}: model fit error", loop.measured, loop.input), "");
    }
    const LoopDesign& scheduled = designed.loops[design.setup.scheduled];
    const LoopCheck& check = scheduled.check;
    if (!check.ran) {
      flag(Verdict::failed, fmt::format("the check did not run: {}", check.problem));
    } else {
      judge(check.overshoot_percent, t.overshoot_warning, t.overshoot_failed, "check overshoot",
            " %");
      judge(std::abs(check.final_error), t.final_error_warning, t.final_error_failed,
            "check |final error|", "");
      if (std::isnan(check.settling_time) && std::abs(check.final_error) <= t.final_error_warning)
        flag(Verdict::warning,
             fmt::format("the check does not settle (2 % band) in its {} steps", check.steps));
    }
    const double gain = scheduled_gain(design, designed);
    if (largest_gain > 0.0 && std::abs(gain) < t.gain_fraction_warning * largest_gain) {
      flag(Verdict::warning,
           fmt::format("local gain d{}/d{} = {:.4g} is {:.2g} % of the grid's largest: near a "
                       "fold, where it changes sign",
                       on, scheduled.input, gain, 100.0 * std::abs(gain) / largest_gain));
    }
    if (before != nullptr && scheduled_gain(design, *before) * gain < 0.0) {
      flag(Verdict::warning,
           fmt::format("local gain d{}/d{} changes sign from {} = {:g}: a fold lies between", on,
                       scheduled.input, on, before->point.targets[design.setup.scheduled]));
    }
    ++design.verdicts[static_cast<std::size_t>(designed.verdict)];
    before = &designed;
  }
}

}  // namespace

const char* to_string(Verdict verdict) {
  switch (verdict) {
    case Verdict::passed:
      return "passed";
    case Verdict::warning:
      return "warning";
    case Verdict::failed:
      return "failed";
  }
  return "failed";
}

const std::vector<std::string>& verdict_threshold_names() {
  static const std::vector<std::string> names = {
      "overshoot_warning", "overshoot_failed", "final_error_warning",  "final_error_failed",
      "fit_error_warning", "fit_error_failed", "gain_fraction_warning"};
  return names;
}

void set_verdict_threshold(VerdictThresholds& thresholds, const std::string& name, double value) {
  double* const fields[] = {&thresholds.overshoot_warning,    &thresholds.overshoot_failed,
                            &thresholds.final_error_warning,  &thresholds.final_error_failed,
                            &thresholds.fit_error_warning,    &thresholds.fit_error_failed,
                            &thresholds.gain_fraction_warning};
  const auto& names = verdict_threshold_names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    throw ConfigError(fmt::format("--threshold {}={:g}: unknown threshold '{}'; expected one of {}",
                                  name, value, name, fmt::join(names, ", ")));
  }
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw ConfigError(
        fmt::format("--threshold {}={:g}: expected a finite value >= 0", name, value));
  }
  *fields[it - names.begin()] = value;
}

std::size_t check_window_steps(double time_constant, double dead_time, double dt) {
  // Less a rounding's worth, so that 10 x 0.85 / 0.1 is 85 steps, not 86.
  const double steps =
      std::ceil(kCheckWindowTimeConstants * (time_constant + dead_time) / dt * (1.0 - 1e-12));
  if (!(steps > static_cast<double>(kMinCheckSteps)))  // NaN too
    return kMinCheckSteps;
  return steps >= static_cast<double>(kMaxCheckSteps) ? kMaxCheckSteps
                                                      : static_cast<std::size_t>(steps);
}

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
  design.constraint_warnings = operating_point_violations(
      experiment.loop().constraints, request.schedule_on, setup.scheduled, points);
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
  std::vector<PidGains> previous;  // the last breakpoint's final gains (the smoothness term's)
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
    const LoopDesign& scheduled = designed.loops[setup.scheduled];
    const std::size_t window =
        request.check_steps > 0
            ? request.check_steps
            : check_window_steps(scheduled.model.kind == ResponseKind::self_regulating
                                     ? scheduled.model.time_constant
                                     : 0.0,
                                 scheduled.dead_time, dt);
    if (request.optimise) {
      optimise_point(experiment, design, designed, request.check_step * spacing, window, p,
                     previous);
    }
    designed.loops[setup.scheduled].check =
        check_point(experiment, design, designed, request.check_step * spacing, window);
    previous = written_gains(designed);
    for (std::size_t l = 0; l < loops; ++l) {
      columns[l][0].push_back(designed.loops[l].written.kp);
      columns[l][1].push_back(designed.loops[l].written.tau_i);
      columns[l][2].push_back(designed.loops[l].written.tau_d);
    }
  }
  judge_points(design);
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
