#include "gainsched/engine/analysis/steady_state.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <Eigen/LU>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"
#include "gainsched/own_solver_plant.hpp"

namespace gs {

namespace {

PlantInputs held_of(const OperatingConditions& conditions) {
  return PlantInputs{conditions.inputs, conditions.disturbances, conditions.parameters};
}

void check_sizes(const Plant& plant, std::size_t states, const OperatingConditions& c) {
  if (states != plant.state_count() || c.inputs.size() != plant.input_count() ||
      c.disturbances.size() != plant.disturbance_count() ||
      c.parameters.size() != plant.parameter_count()) {
    throw Error(fmt::format(
        "steady state: expected {} states, {} inputs, {} disturbances and {} parameters, got {}, "
        "{}, {} and {}",
        plant.state_count(), plant.input_count(), plant.disturbance_count(),
        plant.parameter_count(), states, c.inputs.size(), c.disturbances.size(),
        c.parameters.size()));
  }
}

/// "V (dV/dt = 0.1), Cb (dCb/dt = -2e-05)": the states whose scaled derivative exceeds
/// `tolerance`, the fastest first.
std::string drifting_states(const Plant& plant, const std::vector<double>& x,
                            const std::vector<double>& dxdt, double tolerance) {
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  const auto scaled = [&](std::size_t i) {
    return std::abs(dxdt[i]) / std::max(1.0, std::abs(x[i]));
  };
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return scaled(a) > scaled(b); });
  std::vector<std::string> parts;
  for (const std::size_t i : order) {
    if (!(scaled(i) > tolerance))
      break;
    const std::string& name = plant.states()[i].name;
    parts.push_back(fmt::format("{} (d{}/dt = {:.3g})", name, name, dxdt[i]));
  }
  return fmt::format("{}", fmt::join(parts, ", "));
}

std::string describe_inputs(const Plant& plant, const std::vector<double>& inputs) {
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    parts.push_back(fmt::format("{} = {:.10g}", plant.inputs()[i].name, inputs[i]));
  }
  return fmt::format("{}", fmt::join(parts, ", "));
}

}  // namespace

double steady_state_residual(const Plant& plant, std::span<const double> x,
                             const OperatingConditions& conditions, std::span<double> dxdt) {
  plant.derivatives(0.0, x, held_of(conditions), dxdt);
  double residual = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    // NaN must not pass for "converged": max() would drop it.
    const double scaled = std::abs(dxdt[i]) / std::max(1.0, std::abs(x[i]));
    if (std::isnan(scaled))
      return scaled;
    residual = std::max(residual, scaled);
  }
  return residual;
}

SteadyStateSolver::SteadyStateSolver(const Plant& plant, const SteadyStateOptions& options)
    : plant_(plant), options_(options), integrator_(make_integrator(plant, options.integrator)) {
  if (const std::string reason = missing_derivatives_reason(plant); !reason.empty()) {
    throw ConfigError(
        fmt::format("steady states need the plant's derivatives (dx/dt = 0 is how "
                    "a steady state is recognised), and this plant has none: {}",
                    reason));
  }
  if (!(options.interval > 0.0) || !std::isfinite(options.interval)) {
    throw ConfigError(
        fmt::format("steady state: interval must be positive, got {}", options.interval));
  }
  if (!(options.tolerance > 0.0)) {
    throw ConfigError(
        fmt::format("steady state: tolerance must be positive, got {}", options.tolerance));
  }
  if (!(options.max_time > 0.0)) {
    throw ConfigError(
        fmt::format("steady state: max_time must be positive, got {}", options.max_time));
  }
}

SteadyStateSolver::~SteadyStateSolver() = default;

SteadyState SteadyStateSolver::solve(const std::vector<double>& initial_state,
                                     const OperatingConditions& conditions) {
  check_sizes(plant_, initial_state.size(), conditions);
  SteadyState result;
  result.state = initial_state;
  result.derivative.assign(initial_state.size(), 0.0);
  const PlantInputs held = held_of(conditions);
  result.residual = steady_state_residual(plant_, result.state, conditions, result.derivative);
  while (!(result.residual <= options_.tolerance)) {
    if (result.time >= options_.max_time) {
      result.problem = fmt::format(
          "not settled after integrating {:.6g} time units: residual {:.3g} > tolerance {:.3g}; "
          "still changing: {}",
          result.time, result.residual, options_.tolerance,
          drifting_states(plant_, result.state, result.derivative, options_.tolerance));
      if (result.residual < 1e-5) {
        // Explicit integrators hover at their error tolerance near a stiff steady state, which
        // puts a floor under the residual; an implicit one does not.
        result.problem +=
            " (a small residual that stalls may be the integrator's accuracy: try integrator: "
            "{method: cvode_bdf} in the analysis section, or a larger tolerance)";
      }
      return result;
    }
    const double h = std::min(options_.interval, options_.max_time - result.time);
    try {
      integrator_->advance(held, result.time, h, result.state);
    } catch (const std::exception& e) {
      result.problem =
          fmt::format("integration failed after {:.6g} time units: {}", result.time, e.what());
      return result;
    }
    result.time += h;
    result.residual = steady_state_residual(plant_, result.state, conditions, result.derivative);
    for (std::size_t i = 0; i < result.state.size(); ++i) {
      // Leaving the physical range (a tank draining below empty) ends the search: there is no
      // steady state on this side, and the model is not meant to be integrated further. The
      // slack allows for the integrator's rounding around a bound such as zero.
      const auto& info = plant_.states()[i];
      const double x = result.state[i];
      const double slack_low = 1e-6 * std::max(1.0, std::abs(info.lower));
      const double slack_high = 1e-6 * std::max(1.0, std::abs(info.upper));
      if (!std::isfinite(x) || x < info.lower - slack_low || x > info.upper + slack_high) {
        result.problem = fmt::format(
            "state {} left its physical range [{}, {}] after {:.6g} time "
            "units: {} = {:.6g}; still changing: {}",
            info.name, info.lower, info.upper, result.time, info.name, x,
            drifting_states(plant_, result.state, result.derivative, options_.tolerance));
        return result;
      }
    }
  }
  result.converged = true;
  return result;
}

std::vector<double> SteadyStateSolver::respond(const std::vector<double>& initial_state,
                                               const OperatingConditions& conditions,
                                               double horizon) {
  check_sizes(plant_, initial_state.size(), conditions);
  std::vector<double> x = initial_state;
  const PlantInputs held = held_of(conditions);
  // In intervals, so that one long horizon does not exhaust the integrator's steps per call.
  double t = 0.0;
  while (t < horizon) {
    const double h = std::min(options_.interval, horizon - t);
    integrator_->advance(held, t, h, x);
    t += h;
  }
  return x;
}

std::vector<SweepPoint> sweep_steady_states(const Plant& plant,
                                            const std::vector<double>& initial_state,
                                            const OperatingConditions& base,
                                            const std::vector<SweepAxis>& axes,
                                            const SteadyStateOptions& options, bool continuation) {
  SteadyStateSolver solver(plant, options);
  std::size_t count = axes.empty() ? 0 : 1;
  for (const auto& axis : axes)
    count *= axis.values.size();
  std::vector<SweepPoint> points;
  points.reserve(count);
  std::vector<double> start = initial_state;
  for (std::size_t n = 0; n < count; ++n) {
    OperatingConditions conditions = base;
    std::size_t rest = n;
    for (std::size_t a = axes.size(); a-- > 0;) {
      // The last axis varies fastest.
      conditions.inputs[axes[a].input] = axes[a].values[rest % axes[a].values.size()];
      rest /= axes[a].values.size();
    }
    SweepPoint point{conditions.inputs, solver.solve(start, conditions)};
    if (continuation && point.result.converged)
      start = point.result.state;
    points.push_back(std::move(point));
  }
  return points;
}

GainMatrix gain_matrix(const Plant& plant, const std::vector<double>& initial_state,
                       const OperatingConditions& conditions, const GainSettings& settings,
                       const SteadyStateOptions& options) {
  if (!(settings.relative_step > 0.0)) {
    throw ConfigError(
        fmt::format("gain matrix: relative_step must be positive, got {}", settings.relative_step));
  }
  if (settings.horizon && !(*settings.horizon > 0.0)) {
    throw ConfigError(
        fmt::format("gain matrix: horizon must be positive, got {}", *settings.horizon));
  }
  SteadyStateSolver solver(plant, options);
  GainMatrix result;
  result.operating_point = solver.solve(initial_state, conditions);
  if (!result.operating_point.converged) {
    throw ConfigError(fmt::format("no steady state at the operating point ({}): {}",
                                  describe_inputs(plant, conditions.inputs),
                                  result.operating_point.problem));
  }
  const std::vector<double>& x0 = result.operating_point.state;
  result.gain.resize(static_cast<Eigen::Index>(settings.outputs.size()),
                     static_cast<Eigen::Index>(settings.inputs.size()));
  for (std::size_t j = 0; j < settings.inputs.size(); ++j) {
    const std::size_t input = settings.inputs[j];
    const InputInfo& info = plant.inputs()[input];
    const double u0 = conditions.inputs[input];
    // Relative to the value, or to the input's range around zero, where relative means nothing.
    const double scale =
        u0 != 0.0 ? std::abs(u0) : (info.upper > info.lower ? info.upper - info.lower : 1.0);
    const double step = settings.relative_step * scale;
    result.input_steps.push_back(step);
    std::vector<double> responses[2];
    for (int side = 0; side < 2; ++side) {
      OperatingConditions perturbed = conditions;
      perturbed.inputs[input] = u0 + (side == 0 ? step : -step);
      if (settings.horizon) {
        responses[side] = solver.respond(x0, perturbed, *settings.horizon);
        continue;
      }
      // From the operating point's steady state: the perturbed one is nearby, on the same branch.
      const SteadyState s = solver.solve(x0, perturbed);
      if (!s.converged) {
        throw ConfigError(fmt::format(
            "no steady state with {} = {:.10g} ({:.10g} {} {:.6g}): {}. An output that integrates "
            "has no steady-state gain; set analysis.rga.horizon to use the response after a "
            "finite time instead",
            info.name, perturbed.inputs[input], u0, side == 0 ? '+' : '-', step, s.problem));
      }
      responses[side] = s.state;
    }
    for (std::size_t i = 0; i < settings.outputs.size(); ++i) {
      const std::size_t state = settings.outputs[i];
      result.gain(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          (responses[0][state] - responses[1][state]) / (2.0 * step);
    }
  }
  return result;
}

Eigen::MatrixXd relative_gain_array(const Eigen::MatrixXd& gain) {
  if (gain.rows() != gain.cols() || gain.rows() == 0) {
    throw Error(
        fmt::format("the RGA needs a square gain matrix, got {} x {}", gain.rows(), gain.cols()));
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(gain);
  if (!lu.isInvertible()) {
    throw Error(
        "the gain matrix is singular: some output cannot be moved independently of the "
        "others, and there is no RGA");
  }
  return gain.cwiseProduct(lu.inverse().transpose());
}

std::vector<std::size_t> suggest_pairing(const Eigen::MatrixXd& rga) {
  const auto n = static_cast<std::size_t>(rga.rows());
  if (rga.rows() != rga.cols())
    throw Error("suggest_pairing: the RGA must be square");
  // Exhaustive over permutations: n! stays small for the loop counts a plant has.
  if (n > 9)
    throw Error(fmt::format("suggest_pairing: {} loops are too many to try every pairing", n));
  std::vector<std::size_t> permutation(n);
  std::iota(permutation.begin(), permutation.end(), 0);
  std::vector<std::size_t> best = permutation;
  double best_cost = std::numeric_limits<double>::infinity();
  do {
    double cost = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      cost += std::abs(
          rga(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(permutation[i])) - 1.0);
    }
    // Strictly better only: ties keep the earlier permutation, so the diagonal wins a tie.
    if (cost < best_cost) {
      best_cost = cost;
      best = permutation;
    }
  } while (std::next_permutation(permutation.begin(), permutation.end()));
  return best;
}

}  // namespace gs
