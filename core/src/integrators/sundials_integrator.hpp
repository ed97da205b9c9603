#pragma once
// What the SUNDIALS integrators (CVODE, ARKODE) share beyond the glue: the context, the state
// vector and the callback data, and advance(), one interval from a fresh start with its failures
// reported alike. A backend adds its solver's memory and the calls that restart and evolve it.

#include <span>
#include <string_view>

#include "gainsched/integrator.hpp"
#include "gainsched/plant.hpp"
#include "integrators/sundials_glue.hpp"

namespace gs::detail {

class SundialsIntegrator : public Integrator {
 public:
  SundialsIntegrator(const SundialsIntegrator&) = delete;
  SundialsIntegrator& operator=(const SundialsIntegrator&) = delete;
  ~SundialsIntegrator() override = default;

  void advance(const PlantInputs& held, double t, double dt, std::span<double> x) final;

 protected:
  /// The solver's names for what advance() reports.
  struct SolverCalls {
    FlagNameFunction flag_name;  ///< e.g. CVodeGetReturnFlagName
    const char* evolve;          ///< the call that integrates, e.g. "CVode"
    int too_much_work;           ///< its flag for max_steps reached, e.g. CV_TOO_MUCH_WORK
  };
  /// A SUNDIALS call's flag and name.
  struct CallResult {
    int flag;
    const char* call;
  };

  SundialsIntegrator(const Plant& plant, const IntegratorSettings& settings, SolverCalls calls);

  /// Restarts the solver at (t, state()) for an interval ending at t_end: no step size or
  /// history carried over, t_end the stop time. The first failed call's result, or the last.
  virtual CallResult restart(double t, double t_end) = 0;
  /// Integrates state() to t_end; the solver's flag, with the time it reached in t_reached.
  virtual int evolve(double t_end, double& t_reached) = 0;
  /// The time of the state a failed evolve() left behind.
  virtual double failure_time(double t_reached) const { return t_reached; }

  std::string_view name() const { return method_name(settings().method); }
  /// check_setup() with this solver's flag names.
  void check(int flag, const char* call) const;

  SUNContext context() const { return context_.get(); }
  N_Vector state() const { return y_.get(); }
  /// The solver's user_data.
  CallbackData* callback_data() { return &data_; }
  const CallbackData& callback_data() const { return data_; }

 private:
  SolverCalls calls_;
  // Created first, freed last: a backend's solver memory, which refers to them, is freed before.
  ContextPtr context_;
  VectorPtr y_;
  CallbackData data_;
};

}  // namespace gs::detail
