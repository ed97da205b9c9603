// The Ipopt backend of ShootingSolver: the only file that sees Ipopt's headers (core/CMakeLists.txt
// gives them to it alone).

#include <algorithm>
#include <exception>
#include <mutex>
#include <string>

#include <fmt/format.h>
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "gainsched/error.hpp"
#include "gainsched/optimal_control/shooting_solver.hpp"
#include "optimal_control/shooting_backend.hpp"
#include "optimal_control/shooting_transcription.hpp"

namespace gs {

std::string ipopt_status_text(int code) {
  const auto named = [code](std::string_view name, std::string_view meaning) {
    return fmt::format("Ipopt status {} ({}): {}", name, code, meaning);
  };
  // On the int: a code Ipopt does not declare is no value of the enumeration.
  switch (code) {
    case Ipopt::Solve_Succeeded:
      return named("Solve_Succeeded", "solved");
    case Ipopt::Solved_To_Acceptable_Level:
      return named("Solved_To_Acceptable_Level", "solved to the acceptable tolerances");
    case Ipopt::Infeasible_Problem_Detected:
      return named("Infeasible_Problem_Detected", "the constraints cannot be met");
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return named("Search_Direction_Becomes_Too_Small", "no further progress");
    case Ipopt::Diverging_Iterates:
      return named("Diverging_Iterates", "the iterates grew without bound");
    case Ipopt::User_Requested_Stop:
      return named("User_Requested_Stop", "stopped by a callback");
    case Ipopt::Feasible_Point_Found:
      return named("Feasible_Point_Found", "a feasible point, not an optimum");
    case Ipopt::Maximum_Iterations_Exceeded:
      return named("Maximum_Iterations_Exceeded", "the iteration limit");
    case Ipopt::Restoration_Failed:
      return named("Restoration_Failed", "the feasibility restoration failed");
    case Ipopt::Error_In_Step_Computation:
      return named("Error_In_Step_Computation", "no step could be computed");
    case Ipopt::Maximum_CpuTime_Exceeded:
      return named("Maximum_CpuTime_Exceeded", "the time limit");
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return named("Not_Enough_Degrees_Of_Freedom", "more equality constraints than variables");
    case Ipopt::Invalid_Problem_Definition:
      return named("Invalid_Problem_Definition", "the problem is ill-posed");
    case Ipopt::Invalid_Option:
      return named("Invalid_Option", "an option was refused");
    case Ipopt::Invalid_Number_Detected:
      return named("Invalid_Number_Detected",
                   "a NaN or an infinity in the problem's functions or derivatives");
    case Ipopt::Unrecoverable_Exception:
      return named("Unrecoverable_Exception", "Ipopt failed internally");
    case Ipopt::NonIpopt_Exception_Thrown:
      return named("NonIpopt_Exception_Thrown", "a callback threw");
    case Ipopt::Insufficient_Memory:
      return named("Insufficient_Memory", "out of memory");
    case Ipopt::Internal_Error:
      return named("Internal_Error", "Ipopt failed internally");
  }
  return fmt::format("Ipopt status {} (not a status this Ipopt declares)", code);
}

}  // namespace gs

namespace gs::detail {

namespace {

using Ipopt::Index;
using Ipopt::Number;

// MUMPS (the only linear solver Debian's Ipopt has) keeps global state: one solve at a time.
std::mutex& mumps_lock() {
  static std::mutex lock;
  return lock;
}

// Ipopt reads any bound beyond 1e19 as none.
constexpr double kNoBound = 1e20;

SolveStatus status_of(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
      return SolveStatus::solved;
    case Ipopt::Maximum_Iterations_Exceeded:
      return SolveStatus::iteration_limit;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return SolveStatus::time_limit;
    default:
      return SolveStatus::failed;
  }
}

void write_structure(const std::vector<SparseEntry>& entries, Index* rows, Index* cols) {
  for (std::size_t e = 0; e < entries.size(); ++e) {
    rows[e] = static_cast<Index>(entries[e].row);
    cols[e] = static_cast<Index>(entries[e].column);
  }
}

// The transcription as Ipopt's TNLP, and what Ipopt hands back at the end of a solve.
class IpoptShootingProblem final : public Ipopt::TNLP {
 public:
  explicit IpoptShootingProblem(ShootingTranscription& problem)
      : problem_(problem),
        candidate_(problem.variable_count(), 0.0),
        candidate_z_lower_(problem.control_horizon() * problem.input_count(), 0.0),
        candidate_z_upper_(candidate_z_lower_.size(), 0.0) {}

  /// Before each solve: its starting point (kept alive by the caller until the solve returns).
  void start_from(std::span<const double> guess) {
    guess_ = guess;
    evaluation_error_.clear();
  }
  /// Why the last failed evaluation of this solve failed; empty if none did.
  const std::string& evaluation_error() const { return evaluation_error_; }
  /// Ipopt's final point and input bound multipliers (finalize_solution).
  std::span<const double> candidate() const { return candidate_; }
  std::span<const double> candidate_z_lower() const { return candidate_z_lower_; }
  std::span<const double> candidate_z_upper() const { return candidate_z_upper_; }

  bool get_nlp_info(Index& nv, Index& nc, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    nv = static_cast<Index>(problem_.variable_count());
    nc = static_cast<Index>(problem_.constraint_count());
    nnz_jac = static_cast<Index>(problem_.jacobian_structure().size());
    nnz_h = static_cast<Index>(problem_.hessian_structure().size());
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index nv, Number* wl, Number* wu, Index nc, Number* gl,
                       Number* gu) override {
    problem_.variable_bounds(variables(wl, nv), variables(wu, nv), kNoBound);
    // The shooting constraints are equalities; then the declared limits' rows.
    problem_.constraint_bounds(variables(gl, nc), variables(gu, nc), kNoBound);
    return true;
  }

  bool get_starting_point(Index, bool, Number* w, bool, Number*, Number*, Index, bool,
                          Number*) override {
    std::copy(guess_.begin(), guess_.end(), w);
    return true;
  }

  bool eval_f(Index nv, const Number* w, bool, Number& value) override {
    value = problem_.objective(variables(w, nv));
    return true;
  }

  bool eval_grad_f(Index nv, const Number* w, bool, Number* grad) override {
    problem_.objective_gradient(variables(w, nv), variables(grad, nv));
    return true;
  }

  // Ipopt cuts the step back from a point where an interval could not be integrated.
  bool eval_g(Index nv, const Number* w, bool, Index nc, Number* g) override {
    return evaluated([&] { problem_.constraints(variables(w, nv), variables(g, nc)); });
  }

  bool eval_jac_g(Index nv, const Number* w, bool, Index, Index nnz, Index* rows, Index* cols,
                  Number* values) override {
    if (values == nullptr) {
      write_structure(problem_.jacobian_structure(), rows, cols);
      return true;
    }
    return evaluated([&] { problem_.jacobian_values(variables(w, nv), variables(values, nnz)); });
  }

  bool eval_h(Index nv, const Number* w, bool, Number obj_factor, Index nc, const Number* lambda,
              bool, Index nnz, Index* rows, Index* cols, Number* values) override {
    if (values == nullptr) {
      write_structure(problem_.hessian_structure(), rows, cols);
      return true;
    }
    return evaluated([&] {
      problem_.hessian_values(variables(w, nv), obj_factor, variables(lambda, nc),
                              variables(values, nnz));
    });
  }

  void finalize_solution(Ipopt::SolverReturn, Index nv, const Number* w, const Number* zl,
                         const Number* zu, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    std::copy(w, w + nv, candidate_.begin());
    std::copy(zl, zl + candidate_z_lower_.size(), candidate_z_lower_.begin());
    std::copy(zu, zu + candidate_z_upper_.size(), candidate_z_upper_.begin());
  }

 private:
  template <class Value>
  static std::span<Value> variables(Value* values, Index count) {
    return {values, static_cast<std::size_t>(count)};
  }

  // An evaluation for an Ipopt callback, which no exception may cross: false, with the reason
  // kept for the solve's outcome, when an interval could not be integrated (e.g. the plant's
  // derivatives were not finite there).
  template <class Evaluation>
  bool evaluated(Evaluation&& evaluation) {
    try {
      evaluation();
      return true;
    } catch (const std::exception& error) {
      evaluation_error_ = error.what();
    } catch (...) {
      evaluation_error_ = "a non-standard exception";
    }
    return false;
  }

  ShootingTranscription& problem_;
  std::span<const double> guess_;
  std::vector<double> candidate_, candidate_z_lower_, candidate_z_upper_;
  std::string evaluation_error_;
};

class IpoptShootingBackend final : public ShootingBackend {
 public:
  explicit IpoptShootingBackend(ShootingTranscription& problem)
      : problem_(new IpoptShootingProblem(problem)), app_(IpoptApplicationFactory()) {
    const ShootingSettings& settings = problem.settings();
    auto& options = *app_->Options();
    options.SetIntegerValue("print_level", 0);
    options.SetStringValue("sb", "yes");
    options.SetIntegerValue("max_iter", static_cast<Index>(settings.max_iterations));
    options.SetNumericValue("tol", settings.tolerance);
    if (settings.max_solve_seconds > 0.0)
      options.SetNumericValue("max_cpu_time", settings.max_solve_seconds);
    // The objective is quadratic in the decision variables; leaving out the constraints'
    // curvature (Gauss-Newton) keeps the Hessian constant and positive semi-definite. The
    // convergence test still uses the exact gradients either way.
    if (settings.hessian == HessianApproximation::limited_memory)
      options.SetStringValue("hessian_approximation", "limited-memory");
    else if (settings.hessian == HessianApproximation::gauss_newton)
      options.SetStringValue("hessian_constant", "yes");
    // MUMPS's default 1000 % workspace margin costs page faults at every solve of these small
    // systems; Ipopt raises it again if a factorisation needs it.
    options.SetIntegerValue("mumps_mem_percent", 5);
    // An empty options file name: no ipopt.opt from the working directory changes a result.
    if (app_->Initialize("") != Ipopt::Solve_Succeeded)
      throw Error("Ipopt could not be initialised");
  }

  SolveOutcome solve(std::span<double> plan, std::span<double> input_lower_multipliers,
                     std::span<double> input_upper_multipliers, bool warm) override {
    problem_->start_from(plan);
    SolveOutcome outcome;
    Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
    try {
      const std::lock_guard lock(mumps_lock());
      set_start_options(warm);
      const Ipopt::SmartPtr<Ipopt::TNLP> nlp(Ipopt::GetRawPtr(problem_));
      status = solved_once_ ? app_->ReOptimizeTNLP(nlp) : app_->OptimizeTNLP(nlp);
      solved_once_ = true;
    } catch (const std::exception& e) {
      outcome.message = e.what();
      return outcome;
    }
    outcome.status = status_of(status);
    outcome.message = ipopt_status_text(static_cast<int>(status));
    if (outcome.status != SolveStatus::solved && !problem_->evaluation_error().empty())
      outcome.message +=
          fmt::format("; the last failed evaluation: {}", problem_->evaluation_error());
    if (auto stats = app_->Statistics(); Ipopt::IsValid(stats)) {
      outcome.iterations = static_cast<std::size_t>(stats->IterationCount());
      outcome.objective = stats->FinalObjective();
      double kkt = 0.0;
      stats->Infeasibilities(outcome.dual_infeasibility, outcome.constraint_violation,
                             outcome.complementarity, kkt);
    }
    if (outcome.status == SolveStatus::solved) {
      std::ranges::copy(problem_->candidate(), plan.begin());
      std::ranges::copy(problem_->candidate_z_lower(), input_lower_multipliers.begin());
      std::ranges::copy(problem_->candidate_z_upper(), input_upper_multipliers.begin());
    }
    return outcome;
  }

 private:
  // A cold start (a constant guess) takes Ipopt's defaults. A warm start (a shifted plan, already
  // nearly optimal) starts with a small barrier parameter and leaves the guess where it is:
  // about a third of the iterations on the paper's CSTR (docs/performance.md#nmpc).
  void set_start_options(bool warm) {
    auto& options = *app_->Options();
    options.SetNumericValue("mu_init", warm ? 1e-6 : 0.1);
    options.SetNumericValue("bound_push", warm ? 1e-6 : 1e-2);
    options.SetNumericValue("bound_frac", warm ? 1e-6 : 1e-2);
  }

  Ipopt::SmartPtr<IpoptShootingProblem> problem_;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
  bool solved_once_ = false;
};

}  // namespace

std::unique_ptr<ShootingBackend> make_ipopt_shooting_backend(ShootingTranscription& problem) {
  return std::make_unique<IpoptShootingBackend>(problem);
}

}  // namespace gs::detail
