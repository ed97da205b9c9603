#include "gainsched/engine/design/operating_points.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <Eigen/Dense>

#include "gainsched/error.hpp"
#include "gainsched/plant_derivatives.hpp"

namespace gs::design {
namespace {

/// The square system of the header, its scaled residual and its Jacobian, with buffers sized once.
class InverseSteadyState {
 public:
  InverseSteadyState(const Plant& plant, const OperatingPointProblem& problem,
                     std::span<const double> targets)
      : plant_(plant),
        problem_(problem),
        targets_(targets.begin(), targets.end()),
        n_(plant.state_count()),
        m_(problem.controlled.size()),
        inputs_(problem.held.inputs),
        dxdt_(n_),
        dfdx_(n_ * n_),
        dfdu_(n_ * plant.input_count()),
        scratch_(derivative_scratch_size(plant)) {}

  std::size_t size() const { return n_ + m_; }

  std::span<const double> state(const Eigen::VectorXd& z) const { return {z.data(), n_}; }

  /// Writes the manipulated inputs of z into the full input vector and returns it.
  const std::vector<double>& inputs(const Eigen::VectorXd& z) {
    for (std::size_t j = 0; j < m_; ++j)
      inputs_[problem_.manipulated[j]] = z[static_cast<Eigen::Index>(n_ + j)];
    return inputs_;
  }

  PlantInputs held(const Eigen::VectorXd& z) {
    return PlantInputs{inputs(z), problem_.held.disturbances, problem_.held.parameters};
  }

  /// F(z) scaled row by row (the scaling of NewtonOptions::tolerance); false if not finite.
  bool residual(const Eigen::VectorXd& z, Eigen::VectorXd& scaled) {
    plant_.derivatives(0.0, state(z), held(z), dxdt_);
    scaled.resize(static_cast<Eigen::Index>(size()));
    for (std::size_t i = 0; i < n_; ++i) {
      scaled[static_cast<Eigen::Index>(i)] = dxdt_[i] / row_scale(z, i);
    }
    for (std::size_t j = 0; j < m_; ++j) {
      const double x = z[static_cast<Eigen::Index>(problem_.controlled[j])];
      scaled[static_cast<Eigen::Index>(n_ + j)] =
          (x - targets_[j]) / std::max(1.0, std::abs(targets_[j]));
    }
    return scaled.allFinite();
  }

  /// The Jacobian of the scaled residual.
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& z) {
    const PlantInputs at = held(z);
    state_jacobian(plant_, 0.0, state(z), at, dfdx_, scratch_);
    input_jacobian(plant_, 0.0, state(z), at, dfdu_, scratch_);
    const auto n = static_cast<Eigen::Index>(n_);
    Eigen::MatrixXd j =
        Eigen::MatrixXd::Zero(n + static_cast<Eigen::Index>(m_), n + static_cast<Eigen::Index>(m_));
    for (std::size_t r = 0; r < n_; ++r) {
      const double scale = row_scale(z, r);
      for (std::size_t c = 0; c < n_; ++c)
        j(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = dfdx_[r + c * n_] / scale;
      for (std::size_t k = 0; k < m_; ++k) {
        j(static_cast<Eigen::Index>(r), n + static_cast<Eigen::Index>(k)) =
            dfdu_[r + problem_.manipulated[k] * n_] / scale;
      }
    }
    for (std::size_t k = 0; k < m_; ++k) {
      j(n + static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(problem_.controlled[k])) =
          1.0 / std::max(1.0, std::abs(targets_[k]));
    }
    return j;
  }

 private:
  // The row scale of the residual is frozen at the state where it is evaluated: Newton solves
  // f(x) = 0 whatever the scale, which only weighs the convergence test.
  static double row_scale(const Eigen::VectorXd& z, std::size_t i) {
    return std::max(1.0, std::abs(z[static_cast<Eigen::Index>(i)]));
  }

  const Plant& plant_;
  const OperatingPointProblem& problem_;
  std::vector<double> targets_;
  std::size_t n_;
  std::size_t m_;
  std::vector<double> inputs_;
  std::vector<double> dxdt_;
  std::vector<double> dfdx_;
  std::vector<double> dfdu_;
  std::vector<double> scratch_;
};

/// J with its rows, then its columns, scaled to a largest magnitude of 1, and its LU: the
/// Newton step is solved, and singularity judged, on this one matrix, so the reciprocal
/// condition number reported is the one that decided (a gain of 1e-300 is not singular once
/// scaled; a zero column is, whatever the estimate of a rank-deficient LU would say).
class EquilibratedJacobian {
 public:
  explicit EquilibratedJacobian(Eigen::MatrixXd j)
      : rows_(Eigen::VectorXd::Ones(j.rows())), columns_(Eigen::VectorXd::Ones(j.cols())) {
    for (Eigen::Index r = 0; r < j.rows(); ++r) {
      const double norm = j.row(r).cwiseAbs().maxCoeff();
      if (norm > 0.0) {
        rows_[r] = norm;
        j.row(r) /= norm;
      }
    }
    for (Eigen::Index c = 0; c < j.cols(); ++c) {
      const double norm = j.col(c).cwiseAbs().maxCoeff();
      if (norm > 0.0) {
        columns_[c] = norm;
        j.col(c) /= norm;
      }
    }
    lu_.compute(j);
    // Eigen's estimate is meaningless for a rank-deficient matrix (it gave 0.5 for a zero
    // column): that one is exactly singular.
    rcond_ = lu_.isInvertible() ? lu_.rcond() : 0.0;
  }

  double rcond() const { return rcond_; }
  bool invertible() const { return lu_.isInvertible(); }
  Eigen::Index rank() const { return lu_.rank(); }
  Eigen::Index size() const { return lu_.rows(); }

  /// The solution of J step = -f.
  Eigen::VectorXd newton_step(const Eigen::VectorXd& f) const {
    const Eigen::VectorXd y = lu_.solve(Eigen::VectorXd(-f.cwiseQuotient(rows_)));
    return y.cwiseQuotient(columns_);
  }

  /// "reciprocal condition number 1e-15", or "rank 1 of 2" when exactly singular.
  std::string describe() const {
    if (!invertible())
      return fmt::format("rank {} of {}", rank(), size());
    return fmt::format("reciprocal condition number {:.3g}", rcond_);
  }

 private:
  Eigen::VectorXd rows_;
  Eigen::VectorXd columns_;
  Eigen::FullPivLU<Eigen::MatrixXd> lu_;
  double rcond_ = 0.0;
};

/// "395.4 K", or "0" for a value without a unit or of unit "1" (dimensionless).
std::string with_unit(double value, const std::string& unit) {
  if (unit.empty() || unit == "1")
    return fmt::format("{:.10g}", value);
  return fmt::format("{:.10g} {}", value, unit);
}

std::string describe_targets(const Plant& plant, const OperatingPointProblem& problem,
                             std::span<const double> targets) {
  std::string s;
  for (std::size_t j = 0; j < targets.size(); ++j) {
    s += fmt::format("{}{} = {:g}", j == 0 ? "" : ", ", plant.states()[problem.controlled[j]].name,
                     targets[j]);
  }
  return s;
}

void check_problem(const Plant& plant, const OperatingPointProblem& problem,
                   std::span<const double> targets) {
  const auto duplicated = [](const std::vector<std::size_t>& v) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      for (std::size_t k = i + 1; k < v.size(); ++k) {
        if (v[i] == v[k])
          return true;
      }
    }
    return false;
  };
  if (problem.controlled.empty() || problem.controlled.size() != problem.manipulated.size() ||
      targets.size() != problem.controlled.size()) {
    throw ConfigError(fmt::format(
        "operating points: expected as many manipulated inputs and setpoints as controlled "
        "states, found {} controlled, {} manipulated, {} setpoint(s)",
        problem.controlled.size(), problem.manipulated.size(), targets.size()));
  }
  if (duplicated(problem.controlled) || duplicated(problem.manipulated)) {
    throw ConfigError(
        "operating points: each controlled state needs its own manipulated input (a state or "
        "an input appears twice in the pairing)");
  }
  if (problem.held.inputs.size() != plant.input_count() ||
      problem.held.disturbances.size() != plant.disturbance_count() ||
      problem.held.parameters.size() != plant.parameter_count()) {
    throw ConfigError("operating points: the held conditions do not match the plant's inputs");
  }
}

/// Where a found-looking point breaks the bounds, or "" when it does not.
std::string bound_violation(const Plant& plant, const OperatingPointProblem& problem,
                            const OperatingPoint& point) {
  for (const std::size_t i : problem.manipulated) {
    const InputInfo& info = plant.inputs()[i];
    const double u = point.inputs[i];
    if (u < info.lower || u > info.upper) {
      return fmt::format("needs {} = {}, {} its {} bound {:g}", info.name, with_unit(u, info.unit),
                         u < info.lower ? "below" : "above", u < info.lower ? "lower" : "upper",
                         u < info.lower ? info.lower : info.upper);
    }
  }
  for (std::size_t i = 0; i < plant.state_count(); ++i) {
    const StateInfo& info = plant.states()[i];
    const double x = point.state[i];
    if (x < info.lower || x > info.upper) {
      return fmt::format("its steady state has {} = {}, outside the range [{:g}, {:g}]", info.name,
                         with_unit(x, info.unit), info.lower, info.upper);
    }
  }
  return "";
}

}  // namespace

const char* to_string(OperatingPointStatus status) {
  switch (status) {
    case OperatingPointStatus::found:
      return "found";
    case OperatingPointStatus::outside_bounds:
      return "outside bounds";
    case OperatingPointStatus::singular:
      return "singular";
    case OperatingPointStatus::not_converged:
      return "not converged";
  }
  return "?";
}

OperatingPoint solve_operating_point(const Plant& plant, const OperatingPointProblem& problem,
                                     std::span<const double> targets,
                                     std::span<const double> state_guess,
                                     std::span<const double> input_guess,
                                     const NewtonOptions& options) {
  check_problem(plant, problem, targets);
  const std::size_t n = plant.state_count();
  const std::size_t m = problem.controlled.size();
  InverseSteadyState system(plant, problem, targets);
  Eigen::VectorXd z(static_cast<Eigen::Index>(n + m));
  for (std::size_t i = 0; i < n; ++i)
    z[static_cast<Eigen::Index>(i)] = state_guess[i];
  for (std::size_t j = 0; j < m; ++j)
    z[static_cast<Eigen::Index>(n + j)] = input_guess[problem.manipulated[j]];

  OperatingPoint point;
  point.targets.assign(targets.begin(), targets.end());
  const auto finish = [&](OperatingPointStatus status, std::string problem_text) {
    point.status = status;
    point.state.assign(z.data(), z.data() + n);
    point.inputs = system.inputs(z);
    point.problem = std::move(problem_text);
    return point;
  };
  const std::string where = describe_targets(plant, problem, targets);

  Eigen::VectorXd f;
  Eigen::VectorXd trial_f;
  if (!system.residual(z, f)) {
    return finish(OperatingPointStatus::not_converged,
                  fmt::format("no operating point with {}: the derivatives are not finite at "
                              "the starting guess",
                              where));
  }
  for (point.iterations = 0;; ++point.iterations) {
    point.residual = f.cwiseAbs().maxCoeff();
    const Eigen::MatrixXd j = system.jacobian(z);
    if (!j.allFinite()) {
      // An overflow (a setpoint near the largest double, a model that blows up there): no
      // Jacobian to judge, singular or not.
      return finish(OperatingPointStatus::not_converged,
                    fmt::format("no operating point with {}: the Jacobian is not finite (an "
                                "overflow) after {} iteration(s), at scaled residual {:.3g}",
                                where, point.iterations, point.residual));
    }
    const EquilibratedJacobian jacobian(j);
    point.reciprocal_condition = jacobian.rcond();
    if (point.residual <= options.tolerance) {
      if (point.reciprocal_condition < options.singular_rcond) {
        return finish(
            OperatingPointStatus::singular,
            fmt::format("the operating point with {} is singular ({}{}, after scaling rows and "
                        "columns): a steady-state gain of the pairing vanishes there",
                        where, jacobian.describe(),
                        jacobian.invertible() ? fmt::format(" < {:g}", options.singular_rcond)
                                              : std::string()));
      }
      finish(OperatingPointStatus::found, "");
      const std::string violation = bound_violation(plant, problem, point);
      if (!violation.empty()) {
        point.status = OperatingPointStatus::outside_bounds;
        point.problem =
            fmt::format("no operating point with {} within bounds: it {}", where, violation);
      }
      return point;
    }
    if (point.iterations >= options.max_iterations) {
      return finish(OperatingPointStatus::not_converged,
                    fmt::format("no operating point with {}: Newton did not converge in {} "
                                "iterations (scaled residual {:.3g})",
                                where, options.max_iterations, point.residual));
    }
    const double singular = 1e-3 * options.singular_rcond;
    if (!jacobian.invertible() || point.reciprocal_condition < singular) {
      return finish(
          OperatingPointStatus::singular,
          fmt::format("no operating point with {}: the Jacobian became singular ({}{}, after "
                      "scaling rows and columns) after {} iteration(s), where a steady-state "
                      "gain of the pairing vanishes",
                      where, jacobian.describe(),
                      jacobian.invertible() ? fmt::format(" < {:g}", singular) : std::string(),
                      point.iterations));
    }
    const Eigen::VectorXd step = jacobian.newton_step(f);
    // Damped Newton: halve the step until the residual decreases (Armijo on |F|^2).
    const double norm = f.squaredNorm();
    double lambda = 1.0;
    bool accepted = false;
    bool finite = false;  // whether any trial had finite derivatives
    for (int halving = 0; halving < 40 && !accepted; ++halving, lambda /= 2.0) {
      const Eigen::VectorXd trial = z + lambda * step;
      const bool trial_finite = trial.allFinite() && system.residual(trial, trial_f);
      finite = finite || trial_finite;
      if (trial_finite && trial_f.squaredNorm() <= (1.0 - 1e-4 * lambda) * norm) {
        z = trial;
        f = trial_f;
        accepted = true;
      }
    }
    if (!accepted && !finite) {
      return finish(OperatingPointStatus::not_converged,
                    fmt::format("no operating point with {}: the derivatives are not finite (an "
                                "overflow) all along the Newton step after {} iteration(s), at "
                                "scaled residual {:.3g}",
                                where, point.iterations, point.residual));
    }
    if (!accepted) {
      return finish(OperatingPointStatus::not_converged,
                    fmt::format("no operating point with {}: Newton stalled after {} "
                                "iteration(s) at scaled residual {:.3g} (no step along its "
                                "direction decreases it)",
                                where, point.iterations, point.residual));
    }
  }
}

std::vector<OperatingPoint> continue_operating_points(
    const Plant& plant, const OperatingPointProblem& problem, std::span<const double> base_targets,
    std::size_t scheduled, const std::vector<double>& grid, const OperatingPoint& start,
    const NewtonOptions& options) {
  if (!start.found())
    throw Error("operating points: the continuation must start from a found point");
  if (scheduled >= base_targets.size())
    throw ConfigError("operating points: the scheduled setpoint is not a controlled state");
  std::vector<OperatingPoint> points(grid.size());
  if (grid.empty())
    return points;
  const std::size_t state = problem.controlled[scheduled];
  std::size_t first = 0;
  for (std::size_t i = 1; i < grid.size(); ++i) {
    if (std::abs(grid[i] - start.state[state]) < std::abs(grid[first] - start.state[state]))
      first = i;
  }
  const std::string name = plant.states()[state].name;
  const InputInfo& paired = plant.inputs()[problem.manipulated[scheduled]];

  const auto solve_at = [&](const OperatingPoint& from, double value) {
    std::vector<double> targets(base_targets.begin(), base_targets.end());
    targets[scheduled] = value;
    return solve_operating_point(plant, problem, targets, from.state, from.inputs, options);
  };
  // From `from`, reach `value` in halved sub-steps when one step is too long.
  const auto approach = [&](const OperatingPoint& from, double value) {
    OperatingPoint direct = solve_at(from, value);
    if (direct.found() || direct.status == OperatingPointStatus::outside_bounds)
      return direct;
    OperatingPoint current = from;
    double step = (value - from.targets[scheduled]) / 2.0;
    for (std::size_t halvings = 1; halvings <= options.max_step_halvings;) {
      const double next = current.targets[scheduled] + step;
      const bool last = std::abs(value - next) <= std::abs(step) * 1e-12;
      OperatingPoint trial = solve_at(current, last ? value : next);
      if (trial.found()) {
        if (last)
          return trial;
        current = std::move(trial);
        if (std::abs(value - current.targets[scheduled]) < std::abs(step))
          step = value - current.targets[scheduled];
      } else if (trial.status == OperatingPointStatus::outside_bounds) {
        // The branch leaves the bounds short of `value`: reported for the grid value, where
        // it left them.
        if (!last && trial.problem.find(": it ") != std::string::npos) {
          trial.problem = fmt::format(
              "no operating point with {} = {:g} within bounds: "
              "continuing in sub-steps, at {} = {:g} the branch {}",
              name, value, name, next, trial.problem.substr(trial.problem.find(": it ") + 5));
          trial.targets[scheduled] = value;
        }
        return trial;
      } else {
        step /= 2.0;
        ++halvings;
      }
    }
    direct.problem +=
        fmt::format("; continuing in sub-steps, the branch ends at {} = {:.10g} ({} = {})", name,
                    current.state[state], paired.name,
                    with_unit(current.inputs[problem.manipulated[scheduled]], paired.unit));
    // Newton stalling where the Jacobian is nearly singular, short of the target, is the fold: it
    // minimises the residual, so it stops at the extreme value the branch reaches.
    if (direct.reciprocal_condition < 1e3 * options.singular_rcond) {
      direct.problem += fmt::format(
          "; Newton stalls there where the Jacobian is nearly singular (reciprocal condition "
          "number {:.3g}): the steady-state gain d{}/d{} vanishes near the branch's end, and "
          "{} = {:g} is beyond the {} {} reachable on this branch (about {:.6g})",
          direct.reciprocal_condition, name, paired.name, name, value,
          value > current.state[state] ? "largest" : "smallest", name, current.state[state]);
    }
    return direct;
  };

  points[first] = approach(start, grid[first]);
  for (const int direction : {+1, -1}) {
    const OperatingPoint* last = points[first].found() ? &points[first] : &start;
    for (auto i = static_cast<std::ptrdiff_t>(first) + direction;
         i >= 0 && i < static_cast<std::ptrdiff_t>(grid.size()); i += direction) {
      auto& point = points[static_cast<std::size_t>(i)];
      point = approach(*last, grid[static_cast<std::size_t>(i)]);
      if (point.found())
        last = &point;
    }
  }
  return points;
}

}  // namespace gs::design
