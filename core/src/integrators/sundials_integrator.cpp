#include "integrators/sundials_integrator.hpp"

#include <algorithm>
#include <exception>
#include <utility>

#include <fmt/format.h>

#include "integrators/backends.hpp"

namespace gs::detail {

SundialsIntegrator::SundialsIntegrator(const Plant& plant, const IntegratorSettings& settings,
                                       SolverCalls calls)
    : Integrator(plant, settings), calls_(calls), context_(make_context()) {
  const auto n = static_cast<sunindextype>(plant.state_count());
  data_.plant = &plant;
  // N_VNew_Serial owns its data: advance() copies into it rather than borrowing the caller's
  // span, so a failed step never leaves the caller's state half-written.
  y_.reset(N_VNew_Serial(n, context_.get()));
  check_created(name(), "N_VNew_Serial", y_.get());
  N_VConst(0.0, y_.get());
}

void SundialsIntegrator::check(int flag, const char* call) const {
  check_setup(name(), calls_.flag_name, call, flag);
}

void SundialsIntegrator::advance(const PlantInputs& held, double t, double dt,
                                 std::span<double> x) {
  check_advance_arguments(*this, t, dt, x);
  if (dt == 0.0)
    return;
  data_.held = held;
  data_.error = nullptr;
  data_.nonfinite = false;
  data_.t_accepted = t;

  const auto y = as_span(y_.get());
  std::copy(x.begin(), x.end(), y.begin());
  const double t_end = t + dt;
  if (const CallResult restarted = restart(t, t_end); restarted.flag < 0) {
    fail(t, dt, t, y,
         fmt::format("{} failed with {}", restarted.call,
                     flag_name(calls_.flag_name, restarted.flag)));
  }

  double t_reached = t;
  const int flag = evolve(t_end, t_reached);
  if (data_.error)
    std::rethrow_exception(std::exchange(data_.error, nullptr));
  if (flag < 0) {
    fail(t, dt, failure_time(t_reached), y,
         interval_failure_reason(calls_.evolve, calls_.flag_name, flag, calls_.too_much_work,
                                 settings().max_steps, data_.nonfinite));
  }
  if (!all_finite(y))
    fail(t, dt, t_reached, y, "the state is not finite");
  std::copy(y.begin(), y.end(), x.begin());
}

}  // namespace gs::detail
