#include "gainsched/engine/analysis/setpoint_reachability.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <map>
#include <optional>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/engine/analysis/steady_state.hpp"
#include "gainsched/engine/design/operating_points.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/pid_settings.hpp"
#include "gainsched/scenario.hpp"

namespace gs {
namespace {

using design::OperatingPoint;
using design::OperatingPointProblem;

/// The loops of the pairing: (setpoint index, state, input) per loop of a controller with loops.
std::optional<std::vector<PidLoop>> pairing(const Experiment& experiment,
                                            const std::string& preferred) {
  const auto loops_of = [&](const ControllerSpec& spec) -> std::optional<std::vector<PidLoop>> {
    const auto node = spec.settings.find("loops");
    if (!node)
      return std::nullopt;
    const PidOptions options = read_pid_options(spec.settings);
    const ControllerArgs args{spec.settings, experiment.plant(), experiment.control_loop()};
    std::vector<PidLoop> loops;
    for (const auto& loop : read_pid_loops(*node, args, options, PidBoundsRule::optional,
                                           {"kp", "tau_i", "tau_d", "table"}))
      loops.push_back(loop.loop);
    return loops;
  };
  if (!preferred.empty()) {
    if (auto loops = loops_of(experiment.controller_spec(preferred)))
      return loops;
  }
  for (const auto& spec : experiment.controllers()) {
    if (auto loops = loops_of(spec))
      return loops;
  }
  return std::nullopt;
}

struct Walk {
  bool reached = false;
  OperatingPoint end;  ///< the last point found on the way
};

/// From `start` (found), the setpoint of loop `v` towards `value` in halved sub-steps, the other
/// targets as in `targets`.
Walk walk(const Plant& plant, const OperatingPointProblem& problem, std::vector<double> targets,
          std::size_t v, const OperatingPoint& start, double value) {
  const design::NewtonOptions options;
  Walk w{false, start};
  double step = value - start.targets[v];
  std::size_t halvings = 0;
  for (std::size_t tries = 0; tries < 400 && halvings <= options.max_step_halvings; ++tries) {
    const double next = w.end.targets[v] + step;
    const bool last = std::abs(value - next) <= std::abs(step) * 1e-12;
    targets[v] = last ? value : next;
    OperatingPoint trial =
        design::solve_operating_point(plant, problem, targets, w.end.state, w.end.inputs, options);
    if (trial.found()) {
      w.end = std::move(trial);
      if (last) {
        w.reached = true;
        return w;
      }
      if (std::abs(value - w.end.targets[v]) < std::abs(step))
        step = value - w.end.targets[v];
    } else {
      step /= 2.0;
      ++halvings;
    }
  }
  return w;
}

std::string with_unit(double value, const std::string& unit) {
  // Three digits: at a fold the input is found only roughly (the steady state hardly moves
  // there: the walk ends within 1e-6 of the extreme value but only within about 0.1 K of its Tc
  // on the paper's CSTR).
  return unit.empty() ? fmt::format("{:.3g}", value) : fmt::format("{:.3g} {}", value, unit);
}

}  // namespace

std::vector<UnreachableSetpoint> unreachable_setpoints(
    const Experiment& experiment, const std::vector<const Scenario*>& scenarios,
    const std::string& controller) {
  std::vector<UnreachableSetpoint> found;
  try {
    const auto loops = pairing(experiment, controller);
    if (!loops)
      return found;
    const Plant& plant = experiment.plant();
    const LoopSettings& loop = experiment.loop();
    OperatingPointProblem problem;
    for (const auto& l : *loops) {
      problem.controlled.push_back(l.state_index);
      problem.manipulated.push_back(l.input_index);
    }
    problem.held.inputs = loop.initial_inputs;
    problem.held.parameters = loop.parameters;
    SteadyStateOptions forward;
    forward.interval = loop.dt;
    forward.max_time = 1e4 * loop.dt;
    forward.tolerance = 1e-10;
    forward.integrator = experiment.integrator();
    SteadyStateSolver solver(plant, forward);
    const auto nominal_inputs = plant.nominal_inputs();

    // The unreachable variables of (setpoints, disturbances, initial state), solved once.
    std::map<std::vector<double>, std::vector<UnreachableSetpoint>> cache;
    const auto check = [&](const std::vector<double>& targets,
                           const std::vector<double>& disturbances,
                           const std::vector<double>& initial_state) {
      std::vector<UnreachableSetpoint> reports;
      problem.held.disturbances = disturbances;
      OperatingConditions nominal = problem.held;
      for (const std::size_t j : problem.manipulated)
        nominal.inputs[j] = nominal_inputs[j];
      const SteadyState rest = solver.solve(initial_state, nominal);
      const std::vector<double> guess = rest.converged ? rest.state : initial_state;
      const OperatingPoint direct = design::solve_operating_point(
          plant, problem, targets, guess, nominal.inputs, design::NewtonOptions{});
      for (std::size_t v = 0; v < loops->size() && !direct.found(); ++v) {
        std::vector<double> start_targets = targets;
        start_targets[v] = guess[problem.controlled[v]];
        const OperatingPoint start = design::solve_operating_point(
            plant, problem, start_targets, guess, nominal.inputs, design::NewtonOptions{});
        if (!start.found())
          continue;
        const Walk w = walk(plant, problem, targets, v, start, targets[v]);
        if (w.reached)
          continue;
        UnreachableSetpoint r;
        r.variable = plant.states()[problem.controlled[v]].name;
        r.setpoint = targets[v];
        r.reachable = w.end.state[problem.controlled[v]];
        r.above = r.setpoint > r.reachable;
        r.inputs = w.end.inputs;
        std::vector<std::string> where, others;
        for (std::size_t l = 0; l < loops->size(); ++l) {
          const InputInfo& u = plant.inputs()[problem.manipulated[l]];
          where.push_back(
              fmt::format("{} = {}", u.name, with_unit(r.inputs[problem.manipulated[l]], u.unit)));
          if (l != v) {
            others.push_back(
                fmt::format("{} = {:g}", plant.states()[problem.controlled[l]].name, targets[l]));
          }
        }
        r.message = fmt::format(
            "the setpoint {} = {:g} is not a steady state the plant can reach: the {} steady {} "
            "is about {:.4g}, at {} ({}the other inputs, disturbances and parameters held)",
            r.variable, r.setpoint, r.above ? "largest" : "smallest", r.variable, r.reachable,
            fmt::join(where, ", "),
            others.empty() ? std::string() : fmt::format("with {}; ", fmt::join(others, ", ")));
        reports.push_back(std::move(r));
      }
      return reports;
    };

    for (const Scenario* scenario : scenarios) {
      for (std::size_t s = 0; s < scenario->sub_episodes.size(); ++s) {
        const SubEpisode& sub = scenario->sub_episodes[s];
        // Every step at which a paired setpoint changes starts a segment of constant setpoints.
        std::vector<std::size_t> starts;
        for (const auto& l : *loops) {
          for (const std::size_t start : sub.setpoints.at(l.setpoint_index).start_steps())
            starts.push_back(start);
        }
        std::sort(starts.begin(), starts.end());
        starts.erase(std::unique(starts.begin(), starts.end()), starts.end());
        std::vector<double> previous;  // a stretch that continues the one before is not new
        for (const std::size_t from : starts) {
          if (from >= sub.steps)
            continue;
          std::vector<double> targets, disturbances;
          for (const auto& l : *loops)
            targets.push_back(sub.setpoints[l.setpoint_index].at(from));
          for (const auto& d : sub.disturbances)
            disturbances.push_back(d.at(from));
          std::vector<double> key = targets;
          key.insert(key.end(), disturbances.begin(), disturbances.end());
          key.insert(key.end(), sub.initial_state.begin(), sub.initial_state.end());
          if (key == previous)
            continue;
          previous = key;
          auto cached = cache.find(key);
          if (cached == cache.end())
            cached = cache.emplace(key, check(targets, disturbances, sub.initial_state)).first;
          for (UnreachableSetpoint r : cached->second) {
            r.scenario = scenario->name;
            r.sub_episode = s;
            r.from_step = from;
            std::vector<std::string> at;
            if (scenario->sub_episodes.size() > 1)
              at.push_back(fmt::format("sub-episode {}", s));
            if (from > 0)
              at.push_back(fmt::format("from step {}", from));
            r.message =
                fmt::format("scenario '{}'{}: {}", r.scenario,
                            at.empty() ? "" : fmt::format(" ({})", fmt::join(at, ", ")), r.message);
            found.push_back(std::move(r));
          }
        }
      }
    }
  } catch (const std::exception&) {
    // Advice only: a plant or controller the solver cannot handle is not checked.
    return {};
  }
  return found;
}

}  // namespace gs
