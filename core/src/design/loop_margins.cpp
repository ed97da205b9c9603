#include "gainsched/engine/design/loop_margins.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include <fmt/format.h>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

#include "gainsched/error.hpp"

namespace gs::design {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

/// int_0^h e^{A s} ds b and e^{A h}, from the exponential of [[A, b], [0, 0]] h (A may be
/// singular).
std::pair<Eigen::VectorXd, Eigen::MatrixXd> held_response(const Eigen::MatrixXd& a,
                                                          const Eigen::VectorXd& b, double h) {
  const Eigen::Index n = a.rows();
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + 1, n + 1);
  augmented.topLeftCorner(n, n) = a * h;
  augmented.topRightCorner(n, 1) = b * h;
  const Eigen::MatrixXd e = augmented.exp();
  return {e.topRightCorner(n, 1), e.topLeftCorner(n, n)};
}

/// Degrees wrapped into (-180, 180].
double wrap_degrees(double degrees) {
  double w = std::fmod(degrees + 180.0, 360.0);
  if (w <= 0.0)
    w += 360.0;
  return w - 180.0;
}

class LoopFrequencyResponse {
 public:
  LoopFrequencyResponse(const SampledPlant& plant, const DiscretePid& pid)
      : plant_(plant), pid_(pid) {}

  Complex operator()(double w) const {
    const Complex z = std::polar(1.0, w * plant_.dt);
    const Complex zi = 1.0 / z;
    const Eigen::Index n = plant_.phi.rows();
    const Eigen::MatrixXcd resolvent =
        z * Eigen::MatrixXcd::Identity(n, n) - plant_.phi.cast<Complex>();
    const Eigen::VectorXcd input =
        plant_.gamma0.cast<Complex>() + zi * plant_.gamma1.cast<Complex>();
    const Eigen::VectorXcd x = resolvent.partialPivLu().solve(input);
    const Complex g =
        (plant_.c.cast<Complex>() * x)(0) * std::pow(zi, static_cast<double>(plant_.delay_steps));
    const Complex c = (pid_.q0 + pid_.q1 * zi + pid_.q2 * zi * zi) / (1.0 - zi);
    return c * g;
  }

 private:
  const SampledPlant& plant_;
  DiscretePid pid_;
};

/// The closed loop as a linear map (state, r) -> (next state, y, u), state = [x; u_{k-1} ...
/// u_{k-N-1}; e_{k-1}; e_{k-2}].
struct ClosedLoopStep {
  const SampledPlant& plant;
  DiscretePid pid;
  Eigen::Index n() const { return plant.phi.rows(); }
  Eigen::Index size() const { return n() + static_cast<Eigen::Index>(plant.delay_steps) + 3; }
  void operator()(const Eigen::VectorXd& xi, double r, Eigen::VectorXd& next, double& y,
                  double& u) const {
    const Eigen::Index nx = n();
    const auto delay = static_cast<Eigen::Index>(plant.delay_steps);
    const auto x = xi.head(nx);
    const auto past = xi.segment(nx, delay + 1);
    const double e1 = xi(nx + delay + 1);
    const double e2 = xi(nx + delay + 2);
    y = plant.c.dot(x);
    const double e = r - y;
    u = past(0) + pid.q0 * e + pid.q1 * e1 + pid.q2 * e2;
    const double held = delay == 0 ? u : past(delay - 1);
    next.resize(xi.size());
    next.head(nx) = plant.phi * x + plant.gamma0 * held + plant.gamma1 * past(delay);
    next(nx) = u;
    next.segment(nx + 1, delay) = past.head(delay);
    next(nx + delay + 1) = e;
    next(nx + delay + 2) = e1;
  }
};

double spectral_radius(const Eigen::MatrixXd& m) {
  if (m.size() == 0)
    return 0.0;
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(m, false);
  return solver.eigenvalues().cwiseAbs().maxCoeff();
}

/// Bisection of a sign change of f between lo and hi (in log frequency).
template <typename F>
double bisect(F f, double lo, double hi) {
  double f_lo = f(lo);
  for (int i = 0; i < 80; ++i) {
    const double mid = std::sqrt(lo * hi);
    const double f_mid = f(mid);
    if ((f_mid < 0.0) == (f_lo < 0.0)) {
      lo = mid;
      f_lo = f_mid;
    } else {
      hi = mid;
    }
  }
  return std::sqrt(lo * hi);
}

/// The states the input reaches and that reach the output through the nonzero entries of A:
/// the others are modes of the plant this loop neither moves nor sees (the paper CSTR's
/// integrating volume, in the loop Cb <- Tc), which would sit in the closed loop unchanged.
std::vector<Eigen::Index> loop_states(const Eigen::MatrixXd& a, const Eigen::VectorXd& b,
                                      const Eigen::RowVectorXd& c) {
  const Eigen::Index n = a.rows();
  const double scale = std::max({a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), 1e-300});
  const double zero = 1e-10 * scale;  // difference Jacobians leave rounding where zeros are
  std::vector<bool> reached(static_cast<std::size_t>(n)), seen(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    reached[static_cast<std::size_t>(i)] = std::abs(b(i)) > zero;
    seen[static_cast<std::size_t>(i)] = c(i) != 0.0;
  }
  for (bool grew = true; grew;) {
    grew = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) {
        if (std::abs(a(i, j)) <= zero)
          continue;
        // x_j drives x_i.
        if (reached[static_cast<std::size_t>(j)] && !reached[static_cast<std::size_t>(i)]) {
          reached[static_cast<std::size_t>(i)] = true;
          grew = true;
        }
        if (seen[static_cast<std::size_t>(i)] && !seen[static_cast<std::size_t>(j)]) {
          seen[static_cast<std::size_t>(j)] = true;
          grew = true;
        }
      }
    }
  }
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (reached[static_cast<std::size_t>(i)] && seen[static_cast<std::size_t>(i)])
      kept.push_back(i);
  }
  return kept;
}

}  // namespace

SampledPlant sample_plant(const Eigen::MatrixXd& a_full, const Eigen::VectorXd& b_full,
                          const Eigen::RowVectorXd& c_full, double delay, double dt) {
  if (!(dt > 0.0) || !(delay >= 0.0) || !std::isfinite(delay))
    throw Error(fmt::format("sample_plant: dt = {} must be positive, delay = {} >= 0", dt, delay));
  SampledPlant p;
  p.dt = dt;
  const std::vector<Eigen::Index> kept = loop_states(a_full, b_full, c_full);
  const auto size = static_cast<Eigen::Index>(kept.size());
  Eigen::MatrixXd a(size, size);
  Eigen::VectorXd b(size);
  p.c.resize(size);
  for (Eigen::Index i = 0; i < size; ++i) {
    b(i) = b_full(kept[static_cast<std::size_t>(i)]);
    p.c(i) = c_full(kept[static_cast<std::size_t>(i)]);
    for (Eigen::Index j = 0; j < size; ++j)
      a(i, j) = a_full(kept[static_cast<std::size_t>(i)], kept[static_cast<std::size_t>(j)]);
  }
  // N whole steps and the fraction m; a delay within rounding of a whole number of steps is one.
  double steps = std::floor(delay / dt);
  double m = delay - steps * dt;
  if (m > dt * (1.0 - 1e-12)) {
    steps += 1.0;
    m = 0.0;
  }
  if (m < dt * 1e-12)
    m = 0.0;
  p.delay_steps = static_cast<std::size_t>(steps);
  const auto [gamma_late, phi_late] = held_response(a, b, dt - m);
  const auto [gamma_early, phi_early] = held_response(a, b, m);
  (void)phi_early;
  p.phi = held_response(a, b, dt).second;
  p.gamma0 = gamma_late;
  p.gamma1 = phi_late * gamma_early;
  return p;
}

SampledPlant sample_foptd(double gain, double time_constant, double dead_time, double dt) {
  if (!(time_constant > 0.0))
    throw Error(fmt::format("sample_foptd: tau = {} must be positive", time_constant));
  const Eigen::MatrixXd a = Eigen::MatrixXd::Constant(1, 1, -1.0 / time_constant);
  const Eigen::VectorXd b = Eigen::VectorXd::Constant(1, gain / time_constant);
  const Eigen::RowVectorXd c = Eigen::RowVectorXd::Constant(1, 1.0);
  return sample_plant(a, b, c, dead_time, dt);
}

DiscretePid discrete_pid(const PidGains& gains, const PidOptions& options, double dt) {
  const double derivative = options.derivative_sign * gains.kp * gains.tau_d / dt;
  const double integral = gains.kp / (gains.tau_i + options.tau_i_offset) * dt;
  return {gains.kp + integral + derivative, -gains.kp - 2.0 * derivative, derivative};
}

Eigen::MatrixXd closed_loop_matrix(const SampledPlant& plant, const DiscretePid& pid) {
  const ClosedLoopStep step{plant, pid};
  const Eigen::Index size = step.size();
  Eigen::MatrixXd f(size, size);
  Eigen::VectorXd unit = Eigen::VectorXd::Zero(size), next;
  double y = 0.0, u = 0.0;
  for (Eigen::Index j = 0; j < size; ++j) {
    unit.setZero();
    unit(j) = 1.0;
    step(unit, 0.0, next, y, u);
    f.col(j) = next;
  }
  return f;
}

LoopAnalysis analyse_loop(const SampledPlant& plant, const DiscretePid& pid,
                          const LoopAnalysisOptions& options) {
  LoopAnalysis result;
  LoopMargins& m = result.margins;
  const double nyquist = kPi / plant.dt;
  const LoopFrequencyResponse loop(plant, pid);

  // A fine log grid over six decades below the Nyquist frequency, which it ends on.
  constexpr std::size_t kPerDecade = 300;
  constexpr std::size_t kDecades = 6;
  const std::size_t count = kPerDecade * kDecades + 1;
  std::vector<double> w(count), magnitude(count), phase(count), sensitivity(count);
  for (std::size_t i = 0; i < count; ++i) {
    w[i] = nyquist * std::pow(10.0, -static_cast<double>(kDecades) +
                                        static_cast<double>(i) / static_cast<double>(kPerDecade));
    if (i + 1 == count)
      w[i] = nyquist;
    const Complex l = loop(w[i]);
    magnitude[i] = std::abs(l);
    sensitivity[i] = 1.0 / std::abs(1.0 + l);
    const double angle = std::arg(l) * 180.0 / kPi;
    if (i == 0)
      phase[i] = angle > 0.0 ? angle - 360.0 : angle;
    else
      phase[i] = phase[i - 1] + wrap_degrees(angle - phase[i - 1]);
  }
  // The phase between grid points, on the branch of the grid point below.
  const auto phase_at = [&loop](double frequency, double reference) {
    return reference + wrap_degrees(std::arg(loop(frequency)) * 180.0 / kPi - reference);
  };

  for (std::size_t i = 1; i < count; ++i) {
    // Gain crossovers.
    const double g0 = std::log(magnitude[i - 1]);
    const double g1 = std::log(magnitude[i]);
    if ((g0 > 0.0) != (g1 > 0.0) || g1 == 0.0) {
      const double wc =
          g1 == 0.0
              ? w[i]
              : bisect([&loop](double f) { return std::log(std::abs(loop(f))); }, w[i - 1], w[i]);
      const double pm = wrap_degrees(phase_at(wc, phase[i - 1]) + 180.0);
      if (pm < m.phase_margin_deg) {
        m.phase_margin_deg = pm;
        m.gain_crossover = wc;
      }
      m.delay_margin = std::min(m.delay_margin, pm > 0.0 ? pm * kPi / 180.0 / wc : 0.0);
    }
    // Phase crossovers: the phase passes -180 + 360 k.
    const double line = 360.0 * std::floor((phase[i - 1] + 180.0) / 360.0) - 180.0;
    for (const double target : {line, line + 360.0}) {
      const double h0 = phase[i - 1] - target;
      const double h1 = phase[i] - target;
      if (h0 == 0.0 || !((h0 > 0.0) != (h1 > 0.0) || h1 == 0.0))
        continue;
      const double reference = phase[i - 1];
      const double wp =
          h1 == 0.0 || std::abs(h1) < 1e-9
              ? w[i]
              : bisect([&](double f) { return phase_at(f, reference) - target; }, w[i - 1], w[i]);
      const double gain = std::abs(loop(wp));
      if (gain < 1.0 && 1.0 / gain < m.gain_margin) {
        m.gain_margin = 1.0 / gain;
        m.phase_crossover = wp;
      }
    }
  }
  // At the Nyquist frequency L is real: a negative L there is a phase crossover the grid's last
  // interval may only touch.
  {
    const Complex l = loop(nyquist);
    if (std::abs(l.imag()) <= 1e-9 * std::abs(l) && l.real() < 0.0 && -l.real() < 1.0 &&
        1.0 / -l.real() < m.gain_margin) {
      m.gain_margin = 1.0 / -l.real();
      m.phase_crossover = nyquist;
    }
  }

  // Ms: the grid's peak, refined by golden sections between its neighbours.
  const std::size_t peak = static_cast<std::size_t>(
      std::max_element(sensitivity.begin(), sensitivity.end()) - sensitivity.begin());
  {
    const auto s = [&loop](double f) { return 1.0 / std::abs(1.0 + loop(f)); };
    double lo = std::log(w[peak == 0 ? 0 : peak - 1]);
    double hi = std::log(w[std::min(peak + 1, count - 1)]);
    const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
    for (int i = 0; i < 60; ++i) {
      const double a = hi - ratio * (hi - lo);
      const double b = lo + ratio * (hi - lo);
      if (s(std::exp(a)) > s(std::exp(b)))
        hi = b;
      else
        lo = a;
    }
    const double best = std::min(std::exp(0.5 * (lo + hi)), nyquist);
    m.sensitivity_peak = std::max(sensitivity[peak], s(best));
    m.sensitivity_peak_frequency = s(best) >= sensitivity[peak] ? best : w[peak];
  }

  const Eigen::MatrixXd f = closed_loop_matrix(plant, pid);
  m.spectral_radius = spectral_radius(f);
  m.closed_loop_stable = m.spectral_radius < 1.0;

  // The Bode plot: the fine grid from two decades below the crossover (or the grid's start),
  // thinned to bode_points.
  const double from = std::isnan(m.gain_crossover) ? w.front() : m.gain_crossover / 100.0;
  std::size_t first = 0;
  while (first + 1 < count && w[first + 1] <= from)
    ++first;
  const std::size_t span = count - first;
  const std::size_t points = std::max<std::size_t>(2, std::min(options.bode_points, span));
  for (std::size_t k = 0; k < points; ++k) {
    const std::size_t i = first + (span - 1) * k / (points - 1);
    result.bode.push_back({w[i], magnitude[i], phase[i], sensitivity[i]});
  }

  // Step responses.
  std::size_t samples = options.step_samples;
  if (samples == 0) {
    double rho = m.closed_loop_stable ? m.spectral_radius : 0.0;
    const double open = spectral_radius(plant.phi);
    if (open < 1.0 - 1e-9)
      rho = std::max(rho, open);
    samples = rho > 0.0 && rho < 1.0
                  ? static_cast<std::size_t>(std::ceil(std::log(1e-3) / std::log(rho)))
                  : 200;
    samples = std::clamp<std::size_t>(samples + plant.delay_steps + 10, 50, 2000);
  }
  const ClosedLoopStep step{plant, pid};
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(step.size()), next;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(plant.phi.rows());
  for (std::size_t k = 0; k < samples; ++k) {
    result.time.push_back(static_cast<double>(k) * plant.dt);
    // Open loop: u = 1 from k = 0, so u_{k-N} = 1 for k >= N and u_{k-N-1} = 1 for k > N.
    result.open_loop_step.push_back(plant.c.dot(x));
    const double now = k >= plant.delay_steps ? 1.0 : 0.0;
    const double before = k > plant.delay_steps ? 1.0 : 0.0;
    x = plant.phi * x + plant.gamma0 * now + plant.gamma1 * before;
    double y = 0.0, u = 0.0;
    step(xi, 1.0, next, y, u);
    result.closed_loop_step.push_back(y);
    result.closed_loop_input.push_back(u);
    xi = next;
  }
  return result;
}

}  // namespace gs::design
