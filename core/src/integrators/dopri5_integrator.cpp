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

}  // namespace

std::unique_ptr<Integrator> make_dopri5_integrator(const Plant& plant,
                                                   const IntegratorSettings& settings) {
  return std::make_unique<Dopri5Integrator>(plant, settings);
}

}  // namespace gs::detail
