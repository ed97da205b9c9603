#pragma once
// RAII owners and the callback glue shared by the SUNDIALS integrators (CVODE and ARKODE).

#include <cstddef>
#include <cstdlib>
#include <exception>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>

#include "gainsched/integrator.hpp"
#include "gainsched/plant.hpp"
#include "integrators/backends.hpp"

namespace gs::detail {

struct ContextDeleter {
  void operator()(SUNContext context) const { SUNContext_Free(&context); }
};
struct VectorDeleter {
  void operator()(N_Vector vector) const { N_VDestroy(vector); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix matrix) const { SUNMatDestroy(matrix); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver solver) const { SUNLinSolFree(solver); }
};
struct NonlinearSolverDeleter {
  void operator()(SUNNonlinearSolver solver) const { SUNNonlinSolFree(solver); }
};
// The *GetReturnFlagName functions of SUNDIALS 6 return a malloc'ed string.
struct FreeDeleter {
  void operator()(char* text) const { std::free(text); }
};

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using NonlinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinearSolverDeleter>;

/// What the C callbacks receive as user_data. An exception thrown by the plant is parked here,
/// because unwinding through SUNDIALS' C frames is undefined behaviour.
struct CallbackData {
  const Plant* plant = nullptr;
  PlantInputs held;
  std::exception_ptr error;
  bool nonfinite = false;   ///< a derivative was NaN or infinite during this interval
  double t_accepted = 0.0;  ///< end of the last accepted step (ARKODE reports a stage time)
};

inline std::span<double> as_span(N_Vector v) {
  return {N_VGetArrayPointer(v), static_cast<std::size_t>(N_VGetLength(v))};
}

/// A plant call `evaluate` writing `result`, for a C callback: 0 on success, 1 (recoverable, so
/// the solver retries with a smaller step) when the result is not finite, -1 after the plant
/// threw (the exception parked in `data`) and at every call after that.
template <class Evaluate>
int call_plant(CallbackData& data, std::span<const double> result, Evaluate&& evaluate) {
  // CVODE 6.4 with Adams and fixed-point iteration was seen to retry after a fatal (-1) return,
  // calling a throwing plant ~90,000 times; refusing every call after the first throw makes it
  // give up at once.
  if (data.error)
    return -1;
  try {
    evaluate();
  } catch (...) {
    data.error = std::current_exception();
    return -1;
  }
  if (!all_finite(result)) {
    data.nonfinite = true;
    return 1;
  }
  return 0;
}

/// The RHS callback of both CVODE and ARKODE (call_plant() of the plant's derivatives).
int plant_rhs(double t, N_Vector y, N_Vector ydot, void* user_data);

/// Silences SUNDIALS' own printing to stderr: every failure is reported by an exception instead.
void ignore_sundials_error(int error_code, const char* module, const char* function, char* message,
                           void* user_data);

ContextPtr make_context();

/// CVodeGetReturnFlagName or ERKStepGetReturnFlagName.
using FlagNameFunction = char* (*)(long int);
/// The symbolic name of a SUNDIALS return flag, e.g. "CV_TOO_MUCH_WORK".
std::string flag_name(FlagNameFunction name_of, int flag);

/// Throws IntegrationError naming the method, the SUNDIALS call and its flag if flag < 0.
/// Used while building the solver, before any interval is integrated.
void check_setup(std::string_view method, FlagNameFunction name_of, const char* call, int flag);
/// Throws IntegrationError if a SUNDIALS constructor returned null.
void check_created(std::string_view method, const char* call, const void* created);

/// settings.max_steps as the long that the Set*MaxNumSteps calls take (saturated).
long max_steps_of(const IntegratorSettings& settings);

/// Why the integration of one interval failed with `flag` (the solver call's, e.g. CVode's):
/// too much work (`too_much_work`, CV_TOO_MUCH_WORK or ARK_TOO_MUCH_WORK), a non-finite
/// derivative just beyond the point reached, or the flag itself.
std::string interval_failure_reason(std::string_view solver_call, FlagNameFunction name_of,
                                    int flag, int too_much_work, std::size_t max_steps,
                                    bool nonfinite);

}  // namespace gs::detail
