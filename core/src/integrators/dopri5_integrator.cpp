// The Dormand-Prince 5(4) pair, twice:
//   dopri5 - through Boost.Odeint's controlled stepper (issue 2 asks for an odeint method);
//   dp45   - written out by hand for speed: FSAL, one work buffer, Hairer's PI step-size
//            controller and a step size carried from one control interval to the next.
// Both start every sub-episode from the same initial step estimate (Hairer, Norsett & Wanner).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <boost/numeric/odeint/algebra/default_operations.hpp>
#include <boost/numeric/odeint/algebra/range_algebra.hpp>
#include <boost/numeric/odeint/stepper/controlled_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/controlled_step_result.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta_dopri5.hpp>

#include "integrators/backends.hpp"

namespace gs::detail {
namespace {

namespace odeint = boost::numeric::odeint;

using State = std::vector<double>;
using Dopri5 = odeint::runge_kutta_dopri5<State>;
using ErrorChecker =
    odeint::default_error_checker<double, odeint::range_algebra, odeint::default_operations>;
using Controlled = odeint::controlled_runge_kutta<Dopri5, ErrorChecker>;

// The ODE as odeint wants it: a callable (x, dxdt, t).
struct System {
  const Plant* plant;
  const PlantInputs* held;
  void operator()(const State& x, State& dxdt, double t) const {
    plant->derivatives(t, x, *held, dxdt);
  }
};

// Weighted RMS norm of v with the scale of the error test, for the initial step estimate.
double scaled_rms(const State& v, const State& x, double rtol, double atol) {
  double sum = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double scaled = v[i] / (atol + rtol * std::abs(x[i]));
    sum += scaled * scaled;
  }
  return std::sqrt(sum / static_cast<double>(v.size()));
}

class Dopri5Integrator final : public Integrator {
 public:
  Dopri5Integrator(const Plant& plant, const IntegratorSettings& settings)
      : Integrator(plant, settings),
        // a_dxdt = 0: the tolerance scales with |x| only, as in CVODE and ARKODE, instead of
        // odeint's default that also loosens it by dt * |dx/dt|.
        stepper_(ErrorChecker(settings.atol, settings.rtol, 1.0, 0.0)),
        x_(plant.state_count()),
        dxdt_(plant.state_count()),
        x_next_(plant.state_count()),
        dxdt_next_(plant.state_count()) {
    // odeint sizes its own work vectors on first use; doing it now keeps advance() free of
    // allocation from the very first interval.
    stepper_.adjust_size(x_);
  }

  Dopri5Integrator(const Dopri5Integrator&) = delete;
  Dopri5Integrator& operator=(const Dopri5Integrator&) = delete;
  ~Dopri5Integrator() override = default;

  void advance(const PlantInputs& held, double t, double dt, std::span<double> x) override {
    check_advance_arguments(*this, t, dt, x);
    if (dt == 0.0)
      return;
    std::copy(x.begin(), x.end(), x_.begin());
    if (!all_finite(x_))
      fail(t, dt, t, x_, "the initial state is not finite");

    const System system{&plant(), &held};
    system(x_, dxdt_, t);
    if (!all_finite(dxdt_))
      fail(t, dt, t, x_, "the plant's derivative is not finite");

    const double t_end = t + dt;
    double t_now = t;
    // Every interval starts afresh, so the result depends on (x, inputs, t, dt) only and not on
    // what was integrated before: runs are reproducible whatever a worker did earlier.
    double h = initial_step(system, t, dt);
    std::size_t attempts = 0;
    bool nonfinite = false;
    const auto nonfinite_reason = "the plant's derivative is not finite just beyond this point";
    while (t_now < t_end) {
      if (attempts == settings().max_steps) {
        fail(t, dt, t_now, x_,
             fmt::format(
                 "too many steps: max_steps = {} step attempts did not reach the end of "
                 "the interval{}",
                 settings().max_steps,
                 nonfinite ? "; the plant's derivative was not finite on some of them" : ""));
      }
      ++attempts;
      const double remaining = t_end - t_now;
      // Stretching the last step by up to 1% avoids a sliver of a step just before t_end.
      const bool last = h * 1.01 >= remaining;
      const double tried = last ? remaining : h;
      double step = tried;
      double t_step = t_now;
      bool accepted = stepper_.try_step(system, x_, dxdt_, t_step, x_next_, dxdt_next_, step) ==
                      odeint::success;
      // odeint's error norm skips NaN, so a step through a non-finite derivative can look
      // accepted. Treat it as SUNDIALS treats a recoverable right-hand-side failure: retry
      // with a quarter of the step.
      if ((accepted && (!all_finite(x_next_) || !all_finite(dxdt_next_))) || !std::isfinite(step)) {
        accepted = false;
        nonfinite = true;
        step = 0.25 * tried;
      }
      h = step;  // the step size suggested for the next attempt, accepted or not
      if (accepted) {
        std::swap(x_, x_next_);
        std::swap(dxdt_, dxdt_next_);
        t_now = last ? t_end : t_step;
      } else if (!(h > 0.0) || t_now + h == t_now) {
        fail(
            t, dt, t_now, x_,
            nonfinite ? std::string(nonfinite_reason) : fmt::format("the step size fell to {}", h));
      }
    }
    std::copy(x_.begin(), x_.end(), x.begin());
  }

 private:
  // Hairer, Norsett & Wanner, Solving ODEs I, section II.4: one trial Euler step measures how
  // fast the derivative changes. Uses x_next_ and dxdt_next_ as scratch.
  double initial_step(const System& system, double t, double dt) {
    const double rtol = settings().rtol;
    const double atol = settings().atol;
    const double d0 = scaled_rms(x_, x_, rtol, atol);
    const double d1 = scaled_rms(dxdt_, x_, rtol, atol);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h0 = std::min(h0, dt);
    for (std::size_t i = 0; i < x_.size(); ++i)
      x_next_[i] = x_[i] + h0 * dxdt_[i];
    system(x_next_, dxdt_next_, t + h0);
    for (std::size_t i = 0; i < x_.size(); ++i)
      dxdt_next_[i] -= dxdt_[i];
    const double d2 = scaled_rms(dxdt_next_, x_, rtol, atol) / h0;
    const double d = std::max(d1, d2);
    const double h1 = d <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / d, 1.0 / 5.0);
    const double h = std::min({100.0 * h0, h1, dt});
    // A non-finite derivative at the trial point must not poison the step size; the first
    // try_step will then shrink the step or report the failure.
    return std::isfinite(h) && h > 0.0 ? h : h0;
  }

  Controlled stepper_;
  State x_;
  State dxdt_;
  State x_next_;
  State dxdt_next_;
};

// Dormand & Prince (1980) coefficients as in Hairer's DOPRI5: c, a (lower triangle), b (the
// fifth-order weights, which are also the last row of a: first same as last) and e = b - b*,
// the difference to the embedded fourth-order solution.
namespace dp {
constexpr double c2 = 1.0 / 5.0, c3 = 3.0 / 10.0, c4 = 4.0 / 5.0, c5 = 8.0 / 9.0;
constexpr double a21 = 1.0 / 5.0;
constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0,
                 a54 = -212.0 / 729.0;
constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0,
                 a64 = 49.0 / 176.0, a65 = -5103.0 / 18656.0;
constexpr double b1 = 35.0 / 384.0, b3 = 500.0 / 1113.0, b4 = 125.0 / 192.0, b5 = -2187.0 / 6784.0,
                 b6 = 11.0 / 84.0;
constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0,
                 e5 = -17253.0 / 339200.0, e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
// Hairer's step-size controller: a PI controller (beta = 0.04) with safety factor 0.9 that
// changes the step by a factor within [1/5, 10] (never up right after a rejection).
constexpr double safety = 0.9;
constexpr double beta = 0.04;
constexpr double alpha = 0.2 - 0.75 * beta;  // exponent of the current error
static_assert(alpha - 4.25 * beta < 1e-15 && 4.25 * beta - alpha < 1e-15,
              "advance() computes err^alpha as (err^beta)^4.25");
constexpr double min_factor = 0.2;
constexpr double max_factor = 10.0;
constexpr double min_error = 1e-4;  // the error "remembered" after a very accurate step
// min_error^beta: what the controller keeps of the previous error is its beta-th power.
const double min_error_beta = std::pow(min_error, beta);
constexpr double carry_fraction = 0.7;  // of the last step, tried first in the next interval
}  // namespace dp

// Dormand-Prince 5(4) without Boost.Odeint: its work vectors live in one buffer, the stages are
// written out, and the fifth derivative evaluation of an accepted step is the first of the next
// (FSAL), so a step costs six right-hand sides. The error norm is a weighted RMS, as SUNDIALS',
// with the scale atol + rtol max(|x_n|, |x_n+1|) of Hairer's DOPRI5.
//
// The step size that ended one control interval is the first guess of the next one. That guess
// is part of the integrator's state, so reset() drops it (ClosedLoop calls reset() at the start
// of every sub-episode) and a sub-episode's result depends on that sub-episode alone, not on
// what the same integrator ran before. A failed interval drops it too.
class Dp45Integrator final : public Integrator {
 public:
  Dp45Integrator(const Plant& plant, const IntegratorSettings& settings)
      : Integrator(plant, settings), n_(plant.state_count()), work_(kVectors * n_, 0.0) {}

  Dp45Integrator(const Dp45Integrator&) = delete;
  Dp45Integrator& operator=(const Dp45Integrator&) = delete;
  ~Dp45Integrator() override = default;

  void reset() override {
    h_ = 0.0;
    error_old_beta_ = dp::min_error_beta;
  }

  void advance(const PlantInputs& held, double t, double dt, std::span<double> x) override {
    check_advance_arguments(*this, t, dt, x);
    if (dt == 0.0)
      return;
    double* y = vector(0);
    double* k1 = vector(1);
    double* k2 = vector(2);
    double* k3 = vector(3);
    double* k4 = vector(4);
    double* k5 = vector(5);
    double* k6 = vector(6);
    double* k7 = vector(7);
    double* stage = vector(8);
    double* y_new = vector(9);
    const std::size_t n = n_;
    const double rtol = settings().rtol;
    const double atol = settings().atol;
    const Plant& f = plant();
    const auto rhs = [&f, &held, n](double time, const double* state, double* dxdt) {
      f.derivatives(time, {state, n}, held, {dxdt, n});
    };

    std::copy(x.begin(), x.end(), y);
    if (!all_finite({y, n}))
      fail_and_forget(t, dt, t, {y, n}, "the initial state is not finite");
    // The inputs (or the state, by noise) jumped at the interval boundary: the last derivative
    // of the previous interval is stale, so the first stage is evaluated afresh.
    rhs(t, y, k1);
    if (!all_finite({k1, n}))
      fail_and_forget(t, dt, t, {y, n}, "the plant's derivative is not finite");

    const double t_end = t + dt;
    double t_now = t;
    // The carried step suited the previous inputs; the transient the new ones start makes the
    // same step too long in most intervals (measured on the CSTR at 1.5e-8: the full step was
    // rejected in 94% of the intervals, 0.7 of it in 2.5%, saving 9% of the derivatives).
    double h = h_ > 0.0 ? std::min(dp::carry_fraction * h_, dt)
                        : initial_step(rhs, t, dt, y, k1, stage, k2);
    double h_carry = h;
    bool rejected = false;
    bool nonfinite = false;
    std::size_t attempts = 0;
    while (t_now < t_end) {
      if (attempts == settings().max_steps) {
        fail_and_forget(
            t, dt, t_now, {y, n},
            fmt::format(
                "too many steps: max_steps = {} step attempts did not reach the end of "
                "the interval{}",
                settings().max_steps,
                nonfinite ? "; the plant's derivative was not finite on some of them" : ""));
      }
      ++attempts;
      const double remaining = t_end - t_now;
      // Stretching the last step by up to 1% avoids a sliver of a step just before t_end.
      const bool last = h * 1.01 >= remaining;
      const double s = last ? remaining : h;

      for (std::size_t i = 0; i < n; ++i)
        stage[i] = y[i] + s * dp::a21 * k1[i];
      rhs(t_now + dp::c2 * s, stage, k2);
      for (std::size_t i = 0; i < n; ++i)
        stage[i] = y[i] + s * (dp::a31 * k1[i] + dp::a32 * k2[i]);
      rhs(t_now + dp::c3 * s, stage, k3);
      for (std::size_t i = 0; i < n; ++i)
        stage[i] = y[i] + s * (dp::a41 * k1[i] + dp::a42 * k2[i] + dp::a43 * k3[i]);
      rhs(t_now + dp::c4 * s, stage, k4);
      for (std::size_t i = 0; i < n; ++i) {
        stage[i] =
            y[i] + s * (dp::a51 * k1[i] + dp::a52 * k2[i] + dp::a53 * k3[i] + dp::a54 * k4[i]);
      }
      rhs(t_now + dp::c5 * s, stage, k5);
      for (std::size_t i = 0; i < n; ++i) {
        stage[i] = y[i] + s * (dp::a61 * k1[i] + dp::a62 * k2[i] + dp::a63 * k3[i] +
                               dp::a64 * k4[i] + dp::a65 * k5[i]);
      }
      const double t_next = last ? t_end : t_now + s;
      rhs(t_next, stage, k6);
      for (std::size_t i = 0; i < n; ++i) {
        y_new[i] = y[i] + s * (dp::b1 * k1[i] + dp::b3 * k3[i] + dp::b4 * k4[i] + dp::b5 * k5[i] +
                               dp::b6 * k6[i]);
      }
      rhs(t_next, y_new, k7);

      double sum = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double estimate = s * (dp::e1 * k1[i] + dp::e3 * k3[i] + dp::e4 * k4[i] +
                                     dp::e5 * k5[i] + dp::e6 * k6[i] + dp::e7 * k7[i]);
        const double scale = atol + rtol * std::max(std::abs(y[i]), std::abs(y_new[i]));
        const double scaled = estimate / scale;
        sum += scaled * scaled;
      }
      const double error = std::sqrt(sum / static_cast<double>(n));

      // Every stage enters the error estimate with a non-zero weight (k2 through k3 onwards),
      // so a NaN or infinite derivative anywhere makes it non-finite. Treat it as SUNDIALS
      // treats a recoverable right-hand-side failure: retry with a quarter of the step.
      if (!std::isfinite(error) || !all_finite({y_new, n})) {
        nonfinite = true;
        rejected = true;
        h = 0.25 * s;
        if (!(h > 0.0) || t_now + h == t_now)
          fail_and_forget(t, dt, t_now, {y, n},
                          "the plant's derivative is not finite just beyond this point");
        continue;
      }

      // pow() was a tenth of an interval's time with two calls per step; alpha = 4.25 beta
      // makes one enough: err^alpha = (err^beta)^4 (err^beta)^(1/4).
      const double error_beta = std::pow(error, dp::beta);
      const double error_beta2 = error_beta * error_beta;
      const double grow = error_beta2 * error_beta2 * std::sqrt(std::sqrt(error_beta));
      if (error <= 1.0) {
        double factor = grow / error_old_beta_ / dp::safety;
        factor = std::clamp(factor, 1.0 / dp::max_factor, 1.0 / dp::min_factor);
        double h_next = s / factor;
        if (rejected)
          h_next = std::min(h_next, s);
        error_old_beta_ = std::max(error_beta, dp::min_error_beta);
        rejected = false;
        // A last step cut short to land on t_end says little about the step the dynamics
        // allow: carry the larger of the proposal and the step planned before cutting.
        h_carry = last ? std::max(h_next, h) : h_next;
        std::swap(y, y_new);
        std::swap(k1, k7);
        t_now = t_next;
        h = h_next;
      } else {
        h = s / std::min(1.0 / dp::min_factor, grow / dp::safety);
        rejected = true;
        if (!(h > 0.0) || t_now + h == t_now)
          fail_and_forget(t, dt, t_now, {y, n}, fmt::format("the step size fell to {}", h));
      }
    }
    h_ = h_carry;
    std::copy(y, y + n, x.begin());
  }

 private:
  static constexpr std::size_t kVectors = 10;  // y, k1..k7, stage, y_new

  double* vector(std::size_t i) { return work_.data() + i * n_; }

  // A failure leaves no step size behind: the next interval starts from a fresh estimate.
  [[noreturn]] void fail_and_forget(double t_start, double dt, double t_reached,
                                    std::span<const double> x, const std::string& reason) {
    reset();
    fail(t_start, dt, t_reached, x, reason);
  }

  // Hairer, Norsett & Wanner, Solving ODEs I, section II.4, as dopri5 above: one trial Euler
  // step measures how fast the derivative changes. `trial` and `f_trial` are scratch.
  template <typename Rhs>
  double initial_step(const Rhs& rhs, double t, double dt, const double* y, const double* f0,
                      double* trial, double* f_trial) const {
    const double rtol = settings().rtol;
    const double atol = settings().atol;
    const std::size_t n = n_;
    const auto rms = [&](const double* v) {
      double sum = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double scaled = v[i] / (atol + rtol * std::abs(y[i]));
        sum += scaled * scaled;
      }
      return std::sqrt(sum / static_cast<double>(n));
    };
    const double d0 = rms(y);
    const double d1 = rms(f0);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h0 = std::min(h0, dt);
    for (std::size_t i = 0; i < n; ++i)
      trial[i] = y[i] + h0 * f0[i];
    rhs(t + h0, trial, f_trial);
    for (std::size_t i = 0; i < n; ++i)
      f_trial[i] -= f0[i];
    const double d2 = rms(f_trial) / h0;
    const double d = std::max(d1, d2);
    const double h1 = d <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / d, 1.0 / 5.0);
    const double h = std::min({100.0 * h0, h1, dt});
    // A non-finite derivative at the trial point must not poison the step size; the first
    // step will then shrink or report the failure.
    return std::isfinite(h) && h > 0.0 ? h : h0;
  }

  std::size_t n_;
  std::vector<double> work_;
  double h_ = 0.0;  // the step to try first in the next interval; 0: estimate one
  double error_old_beta_ = dp::min_error_beta;  // max(err_old, min_error)^beta
};

}  // namespace

std::unique_ptr<Integrator> make_dopri5_integrator(const Plant& plant,
                                                   const IntegratorSettings& settings) {
  return std::make_unique<Dopri5Integrator>(plant, settings);
}

std::unique_ptr<Integrator> make_dp45_integrator(const Plant& plant,
                                                 const IntegratorSettings& settings) {
  return std::make_unique<Dp45Integrator>(plant, settings);
}

}  // namespace gs::detail
