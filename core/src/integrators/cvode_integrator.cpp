#include <cvode/cvode.h>
#include <sundials/sundials_types.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <sunnonlinsol/sunnonlinsol_newton.h>

#include <memory>
#include <span>

#include "integrators/backends.hpp"
#include "integrators/sundials_glue.hpp"
#include "integrators/sundials_integrator.hpp"

namespace gs::detail {

namespace {

struct CvodeDeleter {
  void operator()(void* memory) const { CVodeFree(&memory); }
};

int plant_jacobian(double t, N_Vector y, N_Vector, SUNMatrix jacobian, void* user_data, N_Vector,
                   N_Vector, N_Vector) {
  auto& data = *static_cast<CallbackData*>(user_data);
  const auto n = static_cast<std::size_t>(SUNDenseMatrix_Rows(jacobian));
  const std::span<double> dfdx(SUNDenseMatrix_Data(jacobian), n * n);
  return call_plant(data, dfdx, [&] { data.plant->jacobian(t, as_span(y), data.held, dfdx); });
}

class CvodeIntegrator final : public SundialsIntegrator {
 public:
  CvodeIntegrator(const Plant& plant, const IntegratorSettings& settings)
      : SundialsIntegrator(plant, settings, {CVodeGetReturnFlagName, "CVode", CV_TOO_MUCH_WORK}) {
    const bool bdf = settings.method == IntegrationMethod::cvode_bdf;
    const auto n = static_cast<sunindextype>(plant.state_count());

    memory_.reset(CVodeCreate(bdf ? CV_BDF : CV_ADAMS, context()));
    check_created(name(), "CVodeCreate", memory_.get());
    void* const mem = memory_.get();
    check(CVodeSetErrHandlerFn(mem, ignore_sundials_error, nullptr), "CVodeSetErrHandlerFn");
    check(CVodeInit(mem, plant_rhs, 0.0, state()), "CVodeInit");
    check(CVodeSStolerances(mem, settings.rtol, settings.atol), "CVodeSStolerances");
    check(CVodeSetUserData(mem, callback_data()), "CVodeSetUserData");
    check(CVodeSetMaxNumSteps(mem, max_steps_of(settings)), "CVodeSetMaxNumSteps");

    if (bdf) {
      matrix_.reset(SUNDenseMatrix(n, n, context()));
      check_created(name(), "SUNDenseMatrix", matrix_.get());
      linear_solver_.reset(SUNLinSol_Dense(state(), matrix_.get(), context()));
      check_created(name(), "SUNLinSol_Dense", linear_solver_.get());
      check(CVodeSetLinearSolver(mem, linear_solver_.get(), matrix_.get()), "CVodeSetLinearSolver");
      // Without a Jacobian function CVODE falls back to its difference-quotient approximation.
      if (plant.has_jacobian())
        check(CVodeSetJacFn(mem, plant_jacobian), "CVodeSetJacFn");
      nonlinear_solver_.reset(SUNNonlinSol_Newton(state(), context()));
      check_created(name(), "SUNNonlinSol_Newton", nonlinear_solver_.get());
    } else {
      // Adams is for non-stiff plants, where functional iteration converges without a Jacobian.
      nonlinear_solver_.reset(SUNNonlinSol_FixedPoint(state(), 0, context()));
      check_created(name(), "SUNNonlinSol_FixedPoint", nonlinear_solver_.get());
    }
    check(CVodeSetNonlinearSolver(mem, nonlinear_solver_.get()), "CVodeSetNonlinearSolver");
  }

 private:
  // The inputs jump at every interval boundary, so the multistep history of the previous
  // interval describes another ODE: drop it.
  CallResult restart(double t, double t_end) override {
    void* const mem = memory_.get();
    if (const int flag = CVodeReInit(mem, t, state()); flag < 0)
      return {flag, "CVodeReInit"};
    return {CVodeSetStopTime(mem, t_end), "CVodeSetStopTime"};
  }

  int evolve(double t_end, double& t_reached) override {
    return CVode(memory_.get(), t_end, state(), &t_reached, CV_NORMAL);
  }

  // Declaration order is destruction order reversed: CVODE's memory, which refers to everything
  // else (these and the base's context, state and callback data), is freed first.
  MatrixPtr matrix_;
  LinearSolverPtr linear_solver_;
  NonlinearSolverPtr nonlinear_solver_;
  std::unique_ptr<void, CvodeDeleter> memory_;
};

}  // namespace

std::unique_ptr<Integrator> make_cvode_integrator(const Plant& plant,
                                                  const IntegratorSettings& settings) {
  return std::make_unique<CvodeIntegrator>(plant, settings);
}

}  // namespace gs::detail
