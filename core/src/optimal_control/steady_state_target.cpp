#include "gainsched/optimal_control/steady_state_target.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <Eigen/Dense>

#include "gainsched/error.hpp"
#include "gainsched/plant_derivatives.hpp"

namespace gs {

namespace {

constexpr std::size_t kMaxIterations = 200;
// The weight of the scaled rates f_i / scale_i relative to the largest tracking weight: large
// enough that the penalised solution is steady to about 1e-8 before the Newton polish.
constexpr double kPenalty = 1e8;
// The regularisation's weight relative to the largest tracking weight: small enough that the
// tracked states meet a reachable setpoint to about 1e-10 relative, large enough to make the
// steady states that meet it equally well a well-posed choice.
constexpr double kRegularisation = 1e-10;

}  // namespace

SteadyStateTargetSolver::SteadyStateTargetSolver(const Plant& plant,
                                                 std::vector<std::size_t> tracked,
                                                 std::vector<double> weights)
    : plant_(plant), tracked_(std::move(tracked)), weights_(std::move(weights)) {
  if (tracked_.size() != weights_.size()) {
    throw ConfigError(fmt::format("steady-state target: {} tracked states but {} weights",
                                  tracked_.size(), weights_.size()));
  }
  for (const std::size_t s : tracked_) {
    if (s >= plant_.state_count())
      throw ConfigError(fmt::format("steady-state target: state index {} out of range", s));
  }
}

SteadyStateTarget SteadyStateTargetSolver::solve(
    std::span<const double> x0, std::span<const double> u0, std::span<const double> setpoints,
    std::span<const double> lower, std::span<const double> upper,
    std::span<const double> disturbances, std::span<const double> parameters) const {
  const auto n = static_cast<Eigen::Index>(plant_.state_count());
  const auto m = static_cast<Eigen::Index>(plant_.input_count());
  const Eigen::Index nz = n + m;
  const auto nt = static_cast<Eigen::Index>(tracked_.size());
  const Eigen::Index rows = nt + n + nz;

  Eigen::VectorXd z(nz), scale(nz);
  for (Eigen::Index i = 0; i < n; ++i) {
    z[i] = x0[static_cast<std::size_t>(i)];
    scale[i] = std::max(std::abs(z[i]), 1.0);
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    const auto k = static_cast<std::size_t>(i);
    z[n + i] = std::clamp(u0[k], lower[k], upper[k]);
    const double range = upper[k] - lower[k];
    scale[n + i] = std::isfinite(range) && range > 0.0 ? range : std::max(std::abs(z[n + i]), 1.0);
  }
  const Eigen::VectorXd anchor = z;
  const double largest_weight =
      nt == 0 ? 1.0 : std::max(1e-300, *std::max_element(weights_.begin(), weights_.end()));
  const double root_eps = std::sqrt(kRegularisation * largest_weight);
  const double root_penalty = std::sqrt(kPenalty * largest_weight);

  std::vector<double> rates(static_cast<std::size_t>(n), 0.0);
  std::vector<double> a(static_cast<std::size_t>(n * n), 0.0);
  std::vector<double> b(static_cast<std::size_t>(n * m), 0.0);
  std::vector<double> scratch(derivative_scratch_size(plant_), 0.0);
  std::vector<double> x_work(static_cast<std::size_t>(n)), u_work(static_cast<std::size_t>(m));
  const auto load = [&](const Eigen::VectorXd& at) {
    for (Eigen::Index i = 0; i < n; ++i)
      x_work[static_cast<std::size_t>(i)] = at[i];
    for (Eigen::Index i = 0; i < m; ++i)
      u_work[static_cast<std::size_t>(i)] = at[n + i];
  };
  // f(z) into f; false when it cannot be evaluated or is not finite.
  const auto rates_at = [&](const Eigen::VectorXd& at, Eigen::VectorXd& f) {
    load(at);
    try {
      plant_.derivatives(0.0, x_work, PlantInputs{u_work, disturbances, parameters}, rates);
    } catch (const std::exception&) {
      return false;
    }
    f = Eigen::Map<const Eigen::VectorXd>(rates.data(), n);
    return f.allFinite();
  };
  // The stacked residual: the weighted tracking errors, the penalised rates, the regularisation.
  const auto residual = [&](const Eigen::VectorXd& at, Eigen::VectorXd& r) {
    Eigen::VectorXd f;
    if (!rates_at(at, f))
      return false;
    r.resize(rows);
    for (Eigen::Index k = 0; k < nt; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      r[k] =
          std::sqrt(weights_[ku]) * (at[static_cast<Eigen::Index>(tracked_[ku])] - setpoints[ku]);
    }
    r.segment(nt, n) = root_penalty * f.cwiseQuotient(scale.head(n));
    r.tail(nz) = root_eps * (at - anchor).cwiseQuotient(scale);
    return true;
  };
  const auto jacobians_at = [&](const Eigen::VectorXd& at, Eigen::MatrixXd& jf) {
    load(at);
    const PlantInputs held{u_work, disturbances, parameters};
    state_jacobian(plant_, 0.0, x_work, held, a, scratch);
    input_jacobian(plant_, 0.0, x_work, held, b, scratch);
    jf.resize(n, nz);
    jf.leftCols(n) = Eigen::Map<const Eigen::MatrixXd>(a.data(), n, n);
    jf.rightCols(m) = Eigen::Map<const Eigen::MatrixXd>(b.data(), n, m);
    return jf.allFinite();
  };

  // Newton on the states with the inputs held: back onto the steady states after a step (the
  // penalty alone would reject every step long enough to matter, its rates being second order in
  // the step). Skipped where df/dx is singular, as for an integrating state, whose level the
  // penalised problem fixes.
  const auto restore = [&](Eigen::VectorXd& at) {
    Eigen::VectorXd f, f_trial;
    Eigen::MatrixXd j;
    for (int newton = 0; newton < 8 && rates_at(at, f); ++newton) {
      if ((f.cwiseQuotient(scale.head(n))).cwiseAbs().maxCoeff() < 1e-14 || !jacobians_at(at, j))
        return;
      // The least-squares correction of least norm: where df/dx is singular (an integrating
      // state) it corrects what the states can, and the penalty holds the rest.
      const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> lu(j.leftCols(n));
      Eigen::VectorXd trial = at;
      trial.head(n) -= lu.solve(f);
      if (!rates_at(trial, f_trial) || f_trial.cwiseAbs().maxCoeff() >= f.cwiseAbs().maxCoeff())
        return;
      at = trial;
    }
  };

  SteadyStateTarget result;
  Eigen::VectorXd r, r_trial, z_trial;
  Eigen::MatrixXd jf;
  restore(z);
  bool finite = residual(z, r);
  double damping = 1e-3;
  // Levenberg-Marquardt on the penalised least squares, the inputs projected onto their box and
  // those a bound holds (the cost would fall outside) left out of the step.
  for (std::size_t iteration = 0; finite && iteration < kMaxIterations; ++iteration) {
    result.iterations = iteration + 1;
    if (!jacobians_at(z, jf)) {
      finite = false;
      break;
    }
    Eigen::MatrixXd jr = Eigen::MatrixXd::Zero(rows, nz);
    for (Eigen::Index k = 0; k < nt; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      jr(k, static_cast<Eigen::Index>(tracked_[ku])) = std::sqrt(weights_[ku]);
    }
    jr.middleRows(nt, n) = root_penalty * scale.head(n).cwiseInverse().asDiagonal() * jf;
    jr.bottomRows(nz) = (root_eps * scale.cwiseInverse()).asDiagonal();
    const Eigen::VectorXd gradient = jr.transpose() * r;
    for (Eigen::Index i = 0; i < m; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const bool held = (z[n + i] <= lower[k] && gradient[n + i] > 0.0) ||
                        (z[n + i] >= upper[k] && gradient[n + i] < 0.0);
      if (held)
        jr.col(n + i).setZero();
    }
    const double cost = r.squaredNorm();
    bool accepted = false;
    double moved = 0.0;
    for (int attempt = 0; attempt < 30 && !accepted; ++attempt) {
      // Marquardt's scaling: the damping of each variable in proportion to its column of J.
      Eigen::MatrixXd stacked(rows + nz, nz);
      stacked.topRows(rows) = jr;
      const Eigen::VectorXd column_norms =
          jr.colwise().norm().transpose().cwiseMax(root_eps * scale.cwiseInverse());
      stacked.bottomRows(nz) = (std::sqrt(damping) * column_norms).asDiagonal();
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(rows + nz);
      rhs.head(rows) = -r;
      const Eigen::VectorXd step = stacked.colPivHouseholderQr().solve(rhs);
      z_trial = z + step;
      for (Eigen::Index i = 0; i < m; ++i) {
        const auto k = static_cast<std::size_t>(i);
        z_trial[n + i] = std::clamp(z_trial[n + i], lower[k], upper[k]);
      }
      if (step.allFinite())
        restore(z_trial);
      if (step.allFinite() && residual(z_trial, r_trial) && r_trial.squaredNorm() < cost) {
        accepted = true;
        moved = ((z_trial - z).cwiseQuotient(scale)).cwiseAbs().maxCoeff();
        const double decrease = cost - r_trial.squaredNorm();
        z = z_trial;
        r = r_trial;
        // Converged when a nearly undamped (Gauss-Newton) step no longer moves or gains.
        if (damping <= 1e-4 && (moved < 1e-11 || decrease <= 1e-12 * cost))
          result.converged = true;
        damping = std::max(damping / 3.0, 1e-12);
      } else {
        damping *= 4.0;
      }
    }
    if (!accepted) {
      // No step lowers the cost any more: a (local) minimum, to rounding.
      result.converged = true;
    }
    if (result.converged)
      break;
  }
  bool steady = false;
  if (finite) {
    restore(z);
    Eigen::VectorXd f_final;
    steady =
        rates_at(z, f_final) && (f_final.cwiseQuotient(scale.head(n))).cwiseAbs().maxCoeff() < 1e-6;
  }
  result.converged = result.converged && steady;
  result.state.assign(z.data(), z.data() + n);
  result.inputs.assign(z.data() + n, z.data() + nz);
  double distance = 0.0;
  // A setpoint met by a steady state is reachable, however the iteration ended.
  result.reachable = steady;
  for (std::size_t k = 0; k < tracked_.size(); ++k) {
    const double e = result.state[tracked_[k]] - setpoints[k];
    distance += weights_[k] * e * e;
    if (!(std::abs(e) <= 1e-6 * std::max(1.0, std::abs(setpoints[k]))))
      result.reachable = false;
  }
  result.distance = std::sqrt(distance);
  return result;
}

std::vector<SteadyStateTarget> SteadyStateTargetSolver::candidates(
    std::span<const double> x0, std::span<const double> u0, std::span<const double> setpoints,
    std::span<const double> lower, std::span<const double> upper,
    std::span<const double> disturbances, std::span<const double> parameters) const {
  const std::size_t m = plant_.input_count();
  std::vector<SteadyStateTarget> found;
  found.push_back(solve(x0, u0, setpoints, lower, upper, disturbances, parameters));
  std::vector<double> start(u0.begin(), u0.end());
  for (const double t : {0.05, 0.275, 0.5, 0.725, 0.95}) {
    bool moved = false;
    for (std::size_t i = 0; i < m; ++i) {
      if (std::isfinite(lower[i]) && std::isfinite(upper[i]) && lower[i] < upper[i]) {
        start[i] = lower[i] + t * (upper[i] - lower[i]);
        moved = true;
      }
    }
    if (!moved)
      break;
    found.push_back(solve(x0, start, setpoints, lower, upper, disturbances, parameters));
  }
  // A setpoint met (to 1e-6) is met equally well on every branch that meets it; where none
  // meets it, the converged points nearest to it.
  const bool met =
      std::any_of(found.begin(), found.end(), [](const auto& t) { return t.reachable; });
  double best = std::numeric_limits<double>::infinity();
  for (const SteadyStateTarget& t : found) {
    if (t.converged)
      best = std::min(best, t.distance);
  }
  const auto keep = [&](const SteadyStateTarget& t) {
    return met ? t.reachable : t.converged && t.distance <= best + std::max(1e-9, 1e-6 * best);
  };
  const auto same = [&](const SteadyStateTarget& a, const SteadyStateTarget& b) {
    for (std::size_t i = 0; i < m; ++i) {
      const double range = upper[i] - lower[i];
      const double tolerance = std::isfinite(range) && range > 0.0
                                   ? 1e-4 * range
                                   : 1e-6 * std::max(1.0, std::abs(a.inputs[i]));
      if (std::abs(a.inputs[i] - b.inputs[i]) > tolerance)
        return false;
    }
    for (std::size_t i = 0; i < a.state.size(); ++i) {
      if (std::abs(a.state[i] - b.state[i]) > 1e-4 * std::max(1.0, std::abs(a.state[i])))
        return false;
    }
    return true;
  };
  std::vector<SteadyStateTarget> kept;
  for (SteadyStateTarget& t : found) {
    if (!keep(t))
      continue;
    if (std::none_of(kept.begin(), kept.end(), [&](const auto& k) { return same(k, t); }))
      kept.push_back(std::move(t));
  }
  return kept;
}

namespace {

// exp(M) by scaling and squaring a Taylor series: M is small and its norm is reduced below 1/2.
Eigen::MatrixXd exponential(const Eigen::MatrixXd& matrix) {
  const double norm = matrix.cwiseAbs().rowwise().sum().maxCoeff();
  int squarings = 0;
  if (norm > 0.5)
    squarings = static_cast<int>(std::ceil(std::log2(norm / 0.5)));
  const Eigen::MatrixXd scaled = matrix / std::ldexp(1.0, squarings);
  Eigen::MatrixXd sum = Eigen::MatrixXd::Identity(matrix.rows(), matrix.cols());
  Eigen::MatrixXd term = sum;
  for (int k = 1; k <= 18; ++k) {
    term = term * scaled / static_cast<double>(k);
    sum += term;
  }
  for (int s = 0; s < squarings; ++s)
    sum = sum * sum;
  return sum;
}

}  // namespace

bool lqr_terminal_weight(const Plant& plant, std::span<const double> x_s,
                         std::span<const double> u_s, std::span<const double> disturbances,
                         std::span<const double> parameters, double dt,
                         std::span<const std::size_t> tracked, std::span<const double> weights,
                         std::span<const double> input_weights, std::span<double> p) {
  const auto n = static_cast<Eigen::Index>(plant.state_count());
  const auto m = static_cast<Eigen::Index>(plant.input_count());
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t k = 0; k < tracked.size(); ++k) {
    const auto s = static_cast<Eigen::Index>(tracked[k]);
    q(s, s) += weights[k];
  }
  const auto write = [&](const Eigen::MatrixXd& matrix) {
    for (Eigen::Index r = 0; r < n; ++r) {
      for (Eigen::Index c = 0; c < n; ++c)
        p[static_cast<std::size_t>(r * n + c)] = matrix(r, c);
    }
  };
  write(q);
  std::vector<double> a(static_cast<std::size_t>(n * n), 0.0),
      b(static_cast<std::size_t>(n * m), 0.0);
  std::vector<double> scratch(derivative_scratch_size(plant), 0.0);
  const PlantInputs held{u_s, disturbances, parameters};
  state_jacobian(plant, 0.0, x_s, held, a, scratch);
  input_jacobian(plant, 0.0, x_s, held, b, scratch);
  Eigen::MatrixXd continuous = Eigen::MatrixXd::Zero(n + m, n + m);
  continuous.topLeftCorner(n, n) = Eigen::Map<const Eigen::MatrixXd>(a.data(), n, n);
  continuous.topRightCorner(n, m) = Eigen::Map<const Eigen::MatrixXd>(b.data(), n, m);
  if (!continuous.allFinite())
    return false;
  const Eigen::MatrixXd discrete = exponential(continuous * dt);
  const Eigen::MatrixXd ad = discrete.topLeftCorner(n, n);
  const Eigen::MatrixXd bd = discrete.topRightCorner(n, m);
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index i = 0; i < m; ++i)
    r(i, i) = input_weights[static_cast<std::size_t>(i)];
  Eigen::MatrixXd riccati = q;
  for (int iteration = 0; iteration < 100000; ++iteration) {
    const Eigen::MatrixXd gain =
        (r + bd.transpose() * riccati * bd).ldlt().solve(bd.transpose() * riccati * ad);
    Eigen::MatrixXd next = q + ad.transpose() * riccati * (ad - bd * gain);
    next = 0.5 * (next + next.transpose()).eval();
    if (!next.allFinite())
      return false;
    const double change = (next - riccati).cwiseAbs().maxCoeff();
    riccati = next;
    if (change <= 1e-12 * std::max(1.0, riccati.cwiseAbs().maxCoeff())) {
      write(riccati);
      return true;
    }
  }
  return false;
}

}  // namespace gs
