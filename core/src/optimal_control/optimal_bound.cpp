#include "gainsched/engine/optimal_control/optimal_bound.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/optimal_control/steady_state_target.hpp"

namespace gs {

namespace {

// The guesses of OptimalBoundSettings::steady_state_starts: per branch of the first setpoint's
// steady states, the rows (inputs M x m, then states N x n) of each step's setpoint's steady
// state on that branch. A branch whose continuation neither converges nor meets a setpoint is
// left out.
std::vector<std::vector<double>> steady_state_guesses(const Experiment& experiment,
                                                      const SubEpisode& sub, ShootingSolver& solver,
                                                      std::span<const double> u0) {
  const Plant& plant = experiment.plant();
  const LoopSettings& loop = experiment.loop();
  const std::size_t n = plant.state_count(), m = plant.input_count();
  const std::size_t tracked = loop.controlled_states.size();
  const std::size_t nd = plant.disturbance_count();
  std::vector<double> lower(m), upper(m), d(nd);
  for (std::size_t i = 0; i < m; ++i) {
    lower[i] = plant.inputs()[i].lower;
    upper[i] = plant.inputs()[i].upper;
  }
  // The inputs held over every step after the warm-up are held in the steady state too.
  const std::size_t free_from = std::min(loop.warmup_steps, sub.steps);
  if (free_from < sub.steps) {
    for (std::size_t i = 0; i < m; ++i) {
      if (solver.input_lower()[free_from * m + i] == solver.input_upper()[free_from * m + i])
        lower[i] = upper[i] = solver.input_lower()[free_from * m + i];
    }
  }
  const std::vector<double> p =
      loop.parameters.empty() ? plant.default_parameters() : loop.parameters;
  const SteadyStateTargetSolver targets(plant, loop.controlled_states, loop.cost.setpoint_error);
  const auto row = [&](std::size_t j) { return solver.setpoints().subspan(j * tracked, tracked); };
  const auto disturbances = [&](std::size_t j) {
    for (std::size_t i = 0; i < nd; ++i)
      d[i] = solver.disturbances()[j * nd + i];
    return std::span<const double>(d);
  };
  std::vector<std::vector<double>> guesses;
  for (SteadyStateTarget target :
       targets.candidates(sub.initial_state, u0, row(0), lower, upper, disturbances(0), p)) {
    std::vector<double> guess((m + n) * sub.steps);
    bool converged = true;
    for (std::size_t j = 0; j < sub.steps && converged; ++j) {
      if (j > 0 && !std::ranges::equal(row(j), row(j - 1))) {
        target =
            targets.solve(target.state, target.inputs, row(j), lower, upper, disturbances(j), p);
        converged = target.converged || target.reachable;
      }
      for (std::size_t i = 0; i < m; ++i) {
        guess[j * m + i] = std::clamp(target.inputs[i], solver.input_lower()[j * m + i],
                                      solver.input_upper()[j * m + i]);
      }
      std::ranges::copy(target.state,
                        guess.begin() + static_cast<std::ptrdiff_t>(sub.steps * m + j * n));
    }
    if (converged)
      guesses.push_back(std::move(guess));
  }
  return guesses;
}

std::vector<double> solve_sub_episode(const Experiment& experiment, const SubEpisode& sub,
                                      std::size_t index, const OptimalBoundSettings& settings,
                                      std::vector<SolveOutcome>& solves,
                                      std::vector<IntegratorChoice>& integrators,
                                      std::vector<std::string>& starts,
                                      std::vector<std::size_t>& start_count) {
  const Plant& plant = experiment.plant();
  const LoopSettings& loop = experiment.loop();
  const std::size_t m = plant.input_count();
  const std::size_t nd = plant.disturbance_count();
  ShootingSettings shooting;
  shooting.horizon = sub.steps;
  shooting.dt = loop.dt;
  shooting.controlled_states = loop.controlled_states;
  shooting.setpoint_error = loop.cost.setpoint_error;
  shooting.input_change = loop.cost.input_change;
  shooting.terminal_weight = 0.0;
  shooting.state_bounds = settings.state_bounds;
  {
    const std::vector<double> u =
        loop.initial_inputs.empty() ? plant.nominal_inputs() : loop.initial_inputs;
    std::vector<double> d(nd);
    for (std::size_t i = 0; i < nd; ++i)
      d[i] = sub.disturbances[i].at(0);
    // The simulated (true) plant's: the bound is that plant's, not the nominal model's.
    const std::vector<double> p = !sub.parameters.empty()   ? sub.parameters
                                  : loop.parameters.empty() ? plant.default_parameters()
                                                            : loop.parameters;
    integrators.push_back(choose_model_integrator(
        plant, sub.initial_state, PlantInputs{u, d, p}, loop.dt, experiment.integrator(),
        settings.integrator.value_or(ModelIntegratorSettings{true, experiment.integrator()})));
    shooting.integrator = integrators.back().settings;
  }
  shooting.max_iterations = settings.max_iterations;
  shooting.tolerance = settings.tolerance;
  shooting.hessian = settings.hessian;
  // The limits in force in this sub-episode: the loop's, with the scenario's written over them.
  shooting.constraints = sub.constraints;
  for (Constraint& c : shooting.constraints)
    c.hard = true;
  shooting.hard_constraints = settings.hard_constraints;
  shooting.constraint_penalty = settings.constraint_penalty;
  ShootingSolver solver(plant, shooting);

  std::copy(sub.initial_state.begin(), sub.initial_state.end(), solver.initial_state().begin());
  std::copy(loop.initial_inputs.begin(), loop.initial_inputs.end(),
            solver.previous_inputs().begin());
  const std::vector<double>& true_plant = sub.parameters.empty() ? loop.parameters : sub.parameters;
  if (!true_plant.empty())
    std::copy(true_plant.begin(), true_plant.end(), solver.parameters().begin());
  const std::size_t tracked = loop.controlled_states.size();
  for (std::size_t j = 0; j < sub.steps; ++j) {
    // Row j is the setpoint of x_{j+1}, the state step j + 1 is charged for.
    const std::size_t step = std::min(j + 1, sub.steps - 1);
    for (std::size_t k = 0; k < tracked; ++k)
      solver.setpoints()[j * tracked + k] = sub.setpoints[k].at(step);
    for (std::size_t i = 0; i < nd; ++i)
      solver.disturbances()[j * nd + i] = sub.disturbances[i].at(j);
  }
  // Warm-up steps apply the loop's inputs (clamped as the loop clamps them): fixed moves.
  for (std::size_t j = 0; j < std::min(loop.warmup_steps, sub.steps); ++j) {
    for (std::size_t i = 0; i < m; ++i) {
      const double fixed =
          std::clamp(loop.warmup_inputs[i], plant.inputs()[i].lower, plant.inputs()[i].upper);
      solver.input_lower()[j * m + i] = fixed;
      solver.input_upper()[j * m + i] = fixed;
    }
  }
  for (std::size_t j = std::min(loop.warmup_steps, sub.steps); j < sub.steps; ++j) {
    for (const auto& [i, value] : settings.held_inputs) {
      solver.input_lower()[j * m + i] = value;
      solver.input_upper()[j * m + i] = value;
    }
  }
  solver.guess_constant();
  const SolveOutcome outcome = solver.solve();
  solves.push_back(outcome);
  if (outcome.status != SolveStatus::solved) {
    const std::string within =
        sub.constraints.empty()
            ? std::string()
            : fmt::format(
                  " within the {} declared constraint(s), held as hard limits (a limit "
                  "the initial state violates may not be reachable in one step)",
                  sub.constraints.size());
    throw Error(
        fmt::format("optimal bound: sub-episode {} ({} steps) not solved{}: {} after {} "
                    "iterations ({})",
                    index, sub.steps, within, status_name(outcome.status), outcome.iterations,
                    outcome.message));
  }
  std::vector<double> inputs(solver.inputs().begin(), solver.inputs().end());
  starts.emplace_back("constant");
  start_count.push_back(1);
  if (settings.steady_state_starts) {
    const std::vector<double> u0 =
        loop.initial_inputs.empty() ? plant.nominal_inputs() : loop.initial_inputs;
    const auto guesses = steady_state_guesses(experiment, sub, solver, u0);
    for (std::size_t g = 0; g < guesses.size(); ++g) {
      solver.guess_constant();
      std::copy(guesses[g].begin(), guesses[g].begin() + static_cast<std::ptrdiff_t>(m * sub.steps),
                solver.inputs().begin());
      std::copy(guesses[g].begin() + static_cast<std::ptrdiff_t>(m * sub.steps), guesses[g].end(),
                solver.states().begin());
      const SolveOutcome tried = solver.solve();
      ++start_count.back();
      const SolveOutcome& best = solves.back();
      if (tried.status == SolveStatus::solved &&
          tried.objective < best.objective - 1e-6 * std::abs(best.objective)) {
        solves.back() = tried;
        inputs.assign(solver.inputs().begin(), solver.inputs().end());
        starts.back() = fmt::format("steady state {} of {}", g + 1, guesses.size());
      }
    }
  }
  // Ipopt honours the bounds to its own relaxation; the loop would clamp anyway.
  for (std::size_t j = 0; j < sub.steps; ++j) {
    for (std::size_t i = 0; i < m; ++i) {
      double& u = inputs[j * m + i];
      u = std::clamp(u, plant.inputs()[i].lower, plant.inputs()[i].upper);
    }
  }
  return inputs;
}

}  // namespace

void check_optimal_bound_problem(const Experiment& experiment) {
  const LoopSettings& loop = experiment.loop();
  if (std::any_of(loop.input_delay.begin(), loop.input_delay.end(),
                  [](std::size_t d) { return d > 0; })) {
    throw ConfigError(
        "analyze optimal does not model loop.input_delay: the bound would ignore the dead time");
  }
  try {
    refuse_without_derivatives(experiment.plant());
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("the optimal bound cannot be computed for plant '{}': {}",
                                  experiment.plant_plugin(), e.what()));
  }
  if (experiment.plant().input_count() == 0) {
    throw ConfigError(fmt::format(
        "the optimal bound cannot be computed for plant '{}': it has no input to optimise (its "
        "one trajectory is what `simulate` gives with an open_loop controller of `inputs: {{}}`)",
        experiment.plant_plugin()));
  }
}

void check_optimal_bound_problem(const Experiment& experiment, const Scenario& scenario) {
  check_optimal_bound_problem(experiment);
  const Plant& plant = experiment.plant();
  if (!scenario.sampled_parameters.empty()) {
    std::vector<std::string> names;
    for (const ParameterDistribution& d : scenario.sampled_parameters)
      names.push_back(d.name);
    throw ConfigError(fmt::format(
        "scenario '{}' draws its plant per rollout (parameters {}): the optimal bound is that of "
        "one plant, so give the scenario's parameters values, or bound each drawn plant with "
        "`run: {{optimal_bound: true}}` (docs/uncertainty.md)",
        scenario.name, fmt::join(names, ", ")));
  }
  const std::uint64_t per_step = plant.state_count() + plant.input_count();
  for (std::size_t i = 0; i < scenario.sub_episodes.size(); ++i) {
    const std::uint64_t steps = scenario.sub_episodes[i].steps;
    // steps <= limits::episode_steps and per_step is a plant's size: no overflow.
    if (steps * per_step > limits::optimal_bound_variables) {
      throw ConfigError(fmt::format(
          "scenario '{}': the optimal bound of sub-episode {} would be one problem of {} steps x "
          "({} states + {} inputs) = {} variables, more than the limit of {} "
          "(limits::optimal_bound_variables: each sub-episode is one Ipopt problem, whose "
          "memory and time grow with it); "
          "split the scenario into shorter sub-episodes",
          scenario.name, i, steps, plant.state_count(), plant.input_count(), steps * per_step,
          limits::optimal_bound_variables));
    }
  }
}

OptimalBound optimal_bound(const Experiment& experiment, const Scenario& scenario,
                           const OptimalBoundSettings& settings) {
  check_optimal_bound_problem(experiment, scenario);
  const LoopSettings& loop = experiment.loop();
  OptimalBound bound{{experiment.plant().input_count(), {}},
                     Trajectory(std::vector<std::string>{}),
                     {},
                     {},
                     {},
                     {},
                     {}};
  for (std::size_t i = 0; i < scenario.sub_episodes.size(); ++i) {
    bound.inputs.sub_episodes.push_back(solve_sub_episode(experiment, scenario.sub_episodes[i], i,
                                                          settings, bound.solves, bound.integrators,
                                                          bound.starts, bound.start_count));
  }
  ClosedLoop replay(experiment.plant(), loop, experiment.integrator(),
                    PluginPtr<Controller>(nullptr, std::make_unique<PrescribedInputs>(bound.inputs),
                                          "open_loop"));
  // The columns of simulate's trajectory.csv, the constraints' margins included.
  bound.trajectory = Trajectory(replay.trajectory_columns(scenario));
  bound.trajectory.reserve_rows(scenario.total_steps());
  bound.cost = replay.run(scenario, 0, false, &bound.trajectory);
  return bound;
}

}  // namespace gs
