// arkode_butcher.h uses FILE without including <stdio.h>.
#include <cstdio>

#include <arkode/arkode_butcher_erk.h>
#include <arkode/arkode_erkstep.h>

#include <memory>

#include "integrators/backends.hpp"
#include "integrators/sundials_glue.hpp"
#include "integrators/sundials_integrator.hpp"

namespace gs::detail {
namespace {

struct ErkStepDeleter {
  void operator()(void* memory) const { ERKStepFree(&memory); }
};

// After a failure ERKStepEvolve returns the time of the failed stage with the state of the last
// accepted step; recording accepted steps lets the message pair the state with its own time.
int record_accepted_step(double t, N_Vector, void* user_data) {
  static_cast<CallbackData*>(user_data)->t_accepted = t;
  return 0;
}

class ArkodeIntegrator final : public SundialsIntegrator {
 public:
  ArkodeIntegrator(const Plant& plant, const IntegratorSettings& settings)
      : SundialsIntegrator(plant, settings,
                           {ERKStepGetReturnFlagName, "ERKStepEvolve", ARK_TOO_MUCH_WORK}) {
    memory_.reset(ERKStepCreate(plant_rhs, 0.0, state(), context()));
    check_created(name(), "ERKStepCreate", memory_.get());
    void* const mem = memory_.get();
    check(ERKStepSetErrHandlerFn(mem, ignore_sundials_error, nullptr), "ERKStepSetErrHandlerFn");
    check(ERKStepSStolerances(mem, settings.rtol, settings.atol), "ERKStepSStolerances");
    check(ERKStepSetUserData(mem, callback_data()), "ERKStepSetUserData");
    check(ERKStepSetMaxNumSteps(mem, max_steps_of(settings)), "ERKStepSetMaxNumSteps");
    check(ERKStepSetPostprocessStepFn(mem, record_accepted_step), "ERKStepSetPostprocessStepFn");
    // Dormand-Prince 5(4), the pair behind MATLAB's ode45 and SciPy's RK45: a well-known
    // reference point for a non-stiff default.
    check(ERKStepSetTableNum(mem, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum");
  }

 private:
  // The inputs jump at every interval boundary: restart the step-size controller rather than
  // carry over a step size chosen for the previous inputs.
  CallResult restart(double t, double t_end) override {
    void* const mem = memory_.get();
    if (const int flag = ERKStepReInit(mem, plant_rhs, t, state()); flag < 0)
      return {flag, "ERKStepReInit"};
    return {ERKStepSetStopTime(mem, t_end), "ERKStepSetStopTime"};
  }

  int evolve(double t_end, double& t_reached) override {
    return ERKStepEvolve(memory_.get(), t_end, state(), &t_reached, ARK_NORMAL);
  }

  double failure_time(double) const override { return callback_data().t_accepted; }

  // Freed before the context, the state and the callback data it refers to (the base's).
  std::unique_ptr<void, ErkStepDeleter> memory_;
};

}  // namespace

std::unique_ptr<Integrator> make_arkode_integrator(const Plant& plant,
                                                   const IntegratorSettings& settings) {
  return std::make_unique<ArkodeIntegrator>(plant, settings);
}

}  // namespace gs::detail
