#include "gainsched/optimal_control/shooting_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <mutex>

#include <fmt/format.h>
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/own_solver_plant.hpp"
#include "variational_system.hpp"

namespace gs {

std::string_view status_name(SolveStatus status) {
  switch (status) {
    case SolveStatus::solved:
      return "solved";
    case SolveStatus::iteration_limit:
      return "iteration limit";
    case SolveStatus::time_limit:
      return "time limit";
    case SolveStatus::failed:
      break;
  }
  return "failed";
}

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

HessianApproximation parse_hessian_approximation(const ConfigNode& node) {
  const std::string name = node.as_string();
  if (name == "gauss_newton")
    return HessianApproximation::gauss_newton;
  if (name == "exact")
    return HessianApproximation::exact;
  if (name == "limited_memory")
    return HessianApproximation::limited_memory;
  node.fail(fmt::format("expected gauss_newton, exact or limited_memory, got '{}'", name));
}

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

}  // namespace

void refuse_without_derivatives(const Plant& model) {
  if (const std::string reason = missing_derivatives_reason(model); !reason.empty()) {
    throw ConfigError(
        fmt::format("multiple shooting needs the plant's derivatives (the variational equations "
                    "of every shooting interval use df/dx and df/du), and this plant has none: {}",
                    reason));
  }
}

struct ShootingSolver::Impl final : public Ipopt::TNLP {
  Impl(const Plant& model, ShootingSettings s)
      : settings(std::move(s)),
        plant(model),
        system(model),
        n(model.state_count()),
        m(model.input_count()),
        N(settings.horizon),
        M(settings.control_horizon == 0 ? settings.horizon : settings.control_horizon) {
    // Checked before anything asks the plant for a derivative: an own-solver plant answers NaN.
    refuse_without_derivatives(model);
    if (N == 0)
      throw ConfigError("the horizon must be at least 1 control interval");
    if (M > N) {
      throw ConfigError(
          fmt::format("the control horizon ({}) is longer than the horizon ({})", M, N));
    }
    if (!(settings.dt > 0.0))
      throw ConfigError(fmt::format("the control interval dt = {} is not positive", settings.dt));
    const std::size_t tracked = settings.controlled_states.size();
    if (settings.setpoint_error.size() != tracked || settings.input_change.size() != m) {
      throw ConfigError(fmt::format(
          "expected {} setpoint-error weights and {} input-change weights, got {} and {}", tracked,
          m, settings.setpoint_error.size(), settings.input_change.size()));
    }
    for (std::size_t s_index : settings.controlled_states) {
      if (s_index >= n)
        throw ConfigError(fmt::format("tracked state index {} is not below {}", s_index, n));
    }
    integrator = make_integrator(system, settings.integrator);
    x0.assign(n, 0.0);
    u_previous = model.nominal_inputs();
    setpoints.assign(N * tracked, 0.0);
    disturbances.assign(N * model.disturbance_count(), 0.0);
    for (std::size_t j = 0; j < N; ++j) {
      for (std::size_t i = 0; i < model.disturbance_count(); ++i)
        disturbances[j * model.disturbance_count() + i] = model.disturbances()[i].nominal;
    }
    parameters = model.default_parameters();
    lower.resize(M * m);
    upper.resize(M * m);
    for (std::size_t j = 0; j < M; ++j) {
      for (std::size_t i = 0; i < m; ++i) {
        lower[j * m + i] = model.inputs()[i].lower;
        upper[j * m + i] = model.inputs()[i].upper;
      }
    }
    guess.assign(M * m + N * n, 0.0);
    solution = guess;
    candidate = guess;
    z_lower.assign(M * m, 0.0);
    z_upper.assign(M * m, 0.0);
    candidate_z_lower = z_lower;
    candidate_z_upper = z_upper;
    evaluated_at.assign(guess.size(), 0.0);
    intervals.assign(N * system.augmented_size(), 0.0);
    perturbed_state.assign(n, 0.0);
    perturbed_inputs.assign(m, 0.0);
    perturbed_interval.assign(system.augmented_size(), 0.0);
    curvature_base.assign(2 * (n + m), 0.0);
    curvature.assign((n + m) * (n + m), 0.0);

    app = IpoptApplicationFactory();
    auto& options = *app->Options();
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
    if (app->Initialize("") != Ipopt::Solve_Succeeded)
      throw Error("Ipopt could not be initialised");
  }

  // --- the problem's layout
  std::size_t uvar(std::size_t j, std::size_t i) const { return j * m + i; }
  // x_{j+1}, j = 0..N-1
  std::size_t xvar(std::size_t j, std::size_t i) const { return M * m + j * n + i; }
  std::size_t move_of(std::size_t interval) const { return std::min(interval, M - 1); }
  double stage_weight(std::size_t j) const { return j + 1 == N ? settings.terminal_weight : 1.0; }

  bool exact_hessian() const { return settings.hessian == HessianApproximation::exact; }
  // Interval j depends on x_j (a variable from j = 1 on) and u_{move_of(j)}: its Hessian block
  // is over those, states first.
  std::size_t interval_states(std::size_t j) const { return j == 0 ? 0 : n; }
  std::size_t interval_variable(std::size_t j, std::size_t c) const {
    const std::size_t states = interval_states(j);
    return c < states ? xvar(j - 1, c) : uvar(move_of(j), c - states);
  }
  std::size_t constraint_curvature_entries() const {
    if (!exact_hessian())
      return 0;
    std::size_t entries = 0;
    for (std::size_t j = 0; j < N; ++j) {
      const std::size_t p = interval_states(j) + m;
      entries += p * (p + 1) / 2;
    }
    return entries;
  }

  // g_c = sum_i lambda_i dF_i/dv_c of interval j at its variables v (x_j, u), from the
  // sensitivities in z.
  void weighted_sensitivities(std::size_t j, const double* z, const Number* lambda,
                              double* g) const {
    const std::size_t states = interval_states(j);
    for (std::size_t c = 0; c < states + m; ++c) {
      const double* column = c < states ? z + n + c * n : z + n + n * n + (c - states) * n;
      double sum = 0.0;
      for (std::size_t i = 0; i < n; ++i)
        sum += lambda[j * n + i] * column[i];
      g[c] = sum;
    }
  }

  // The curvature of lambda_j^T F over interval j's variables (symmetrised), into `curvature`:
  // forward differences of the weighted sensitivities, one integration per variable.
  void interval_curvature(std::size_t j, const Number* w, const Number* lambda) {
    const std::size_t states = interval_states(j);
    const std::size_t p = states + m;
    const std::size_t nd = plant.disturbance_count();
    const std::size_t move = move_of(j);
    weighted_sensitivities(j, intervals.data() + j * system.augmented_size(), lambda,
                           curvature_base.data());
    for (std::size_t c = 0; c < p; ++c) {
      std::copy(w + uvar(move, 0), w + uvar(move, 0) + m, perturbed_inputs.begin());
      if (states > 0)
        std::copy(w + xvar(j - 1, 0), w + xvar(j - 1, 0) + n, perturbed_state.begin());
      else
        std::copy(x0.begin(), x0.end(), perturbed_state.begin());
      double& v = c < states ? perturbed_state[c] : perturbed_inputs[c - states];
      // sqrt(eps) relative: the forward difference's truncation and rounding errors balance.
      const double h = 1.5e-8 * std::max(1.0, std::abs(v));
      v += h;
      system.start(perturbed_state, perturbed_interval);
      const PlantInputs held{perturbed_inputs,
                             std::span<const double>(disturbances.data() + j * nd, nd), parameters};
      integrator->reset();
      integrator->advance(held, t0 + static_cast<double>(j) * settings.dt, settings.dt,
                          perturbed_interval);
      weighted_sensitivities(j, perturbed_interval.data(), lambda, curvature_base.data() + p);
      for (std::size_t r = 0; r < p; ++r)
        curvature[r * p + c] = (curvature_base[p + r] - curvature_base[r]) / h;
    }
    for (std::size_t r = 0; r < p; ++r) {
      for (std::size_t c = 0; c < r; ++c) {
        const double mean = 0.5 * (curvature[r * p + c] + curvature[c * p + r]);
        curvature[r * p + c] = curvature[c * p + r] = mean;
      }
    }
  }

  // Integrates every interval (values and sensitivities) at w unless already done there.
  void integrate(const Number* w) {
    const std::size_t size = guess.size();
    if (has_evaluation && std::memcmp(w, evaluated_at.data(), size * sizeof(double)) == 0)
      return;
    has_evaluation = false;
    const std::size_t aug = system.augmented_size();
    const std::size_t nd = plant.disturbance_count();
    for (std::size_t j = 0; j < N; ++j) {
      const std::span<double> z(intervals.data() + j * aug, aug);
      system.start(
          j == 0 ? std::span<const double>(x0) : std::span<const double>(w + xvar(j - 1, 0), n), z);
      const PlantInputs held{std::span<const double>(w + uvar(move_of(j), 0), m),
                             std::span<const double>(disturbances.data() + j * nd, nd), parameters};
      integrator->reset();
      integrator->advance(held, t0 + static_cast<double>(j) * settings.dt, settings.dt, z);
    }
    std::copy(w, w + size, evaluated_at.begin());
    has_evaluation = true;
  }

  // integrate(w) for an Ipopt callback, which no exception may cross: false, with the reason
  // kept for the solve's outcome, when an interval could not be integrated (e.g. the plant's
  // derivatives were not finite there).
  bool evaluate(const Number* w) {
    try {
      integrate(w);
      return true;
    } catch (const std::exception& error) {
      evaluation_error = error.what();
    } catch (...) {
      evaluation_error = "a non-standard exception";
    }
    return false;
  }

  // --- Ipopt::TNLP
  bool get_nlp_info(Index& nv, Index& nc, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    nv = static_cast<Index>(M * m + N * n);
    nc = static_cast<Index>(N * n);
    nnz_jac = static_cast<Index>(N * n + (N - 1) * n * n + N * n * m);
    nnz_h = static_cast<Index>(N * settings.controlled_states.size() + M * m + (M - 1) * m +
                               constraint_curvature_entries());
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* wl, Number* wu, Index nc, Number* gl, Number* gu) override {
    std::copy(lower.begin(), lower.end(), wl);
    std::copy(upper.begin(), upper.end(), wu);
    for (std::size_t j = 0; j < N; ++j) {
      for (std::size_t i = 0; i < n; ++i) {
        const auto& info = plant.states()[i];
        wl[xvar(j, i)] = settings.state_bounds ? std::max(info.lower, -kNoBound) : -kNoBound;
        wu[xvar(j, i)] = settings.state_bounds ? std::min(info.upper, kNoBound) : kNoBound;
      }
    }
    std::fill(gl, gl + nc, 0.0);
    std::fill(gu, gu + nc, 0.0);
    return true;
  }

  bool get_starting_point(Index, bool, Number* w, bool, Number*, Number*, Index, bool,
                          Number*) override {
    std::copy(guess.begin(), guess.end(), w);
    return true;
  }

  bool eval_f(Index, const Number* w, bool, Number& value) override {
    const std::size_t tracked = settings.controlled_states.size();
    double sum = 0.0;
    for (std::size_t j = 0; j < N; ++j) {
      for (std::size_t k = 0; k < tracked; ++k) {
        const double e = setpoints[j * tracked + k] - w[xvar(j, settings.controlled_states[k])];
        sum += stage_weight(j) * settings.setpoint_error[k] * e * e;
      }
    }
    for (std::size_t j = 0; j < M; ++j) {
      for (std::size_t i = 0; i < m; ++i) {
        const double before = j == 0 ? u_previous[i] : w[uvar(j - 1, i)];
        const double change = w[uvar(j, i)] - before;
        sum += settings.input_change[i] * change * change;
      }
    }
    value = sum;
    return true;
  }

  bool eval_grad_f(Index nv, const Number* w, bool, Number* grad) override {
    std::fill(grad, grad + nv, 0.0);
    const std::size_t tracked = settings.controlled_states.size();
    for (std::size_t j = 0; j < N; ++j) {
      for (std::size_t k = 0; k < tracked; ++k) {
        const std::size_t v = xvar(j, settings.controlled_states[k]);
        grad[v] -= 2.0 * stage_weight(j) * settings.setpoint_error[k] *
                   (setpoints[j * tracked + k] - w[v]);
      }
    }
    for (std::size_t j = 0; j < M; ++j) {
      for (std::size_t i = 0; i < m; ++i) {
        const double before = j == 0 ? u_previous[i] : w[uvar(j - 1, i)];
        const double change = 2.0 * settings.input_change[i] * (w[uvar(j, i)] - before);
        grad[uvar(j, i)] += change;
        if (j > 0)
          grad[uvar(j - 1, i)] -= change;
      }
    }
    return true;
  }

  bool eval_g(Index, const Number* w, bool, Index, Number* g) override {
    if (!evaluate(w))
      return false;  // Ipopt cuts the step back
    const std::size_t aug = system.augmented_size();
    for (std::size_t j = 0; j < N; ++j) {
      for (std::size_t i = 0; i < n; ++i)
        g[j * n + i] = intervals[j * aug + i] - w[xvar(j, i)];
    }
    return true;
  }

  bool eval_jac_g(Index, const Number* w, bool, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    const std::size_t aug = system.augmented_size();
    if (values == nullptr) {
      std::size_t e = 0;
      for (std::size_t j = 0; j < N; ++j) {
        for (std::size_t c = 0; c < n && j > 0; ++c) {
          for (std::size_t i = 0; i < n; ++i, ++e) {
            rows[e] = static_cast<Index>(j * n + i);
            cols[e] = static_cast<Index>(xvar(j - 1, c));
          }
        }
        for (std::size_t c = 0; c < m; ++c) {
          for (std::size_t i = 0; i < n; ++i, ++e) {
            rows[e] = static_cast<Index>(j * n + i);
            cols[e] = static_cast<Index>(uvar(move_of(j), c));
          }
        }
        for (std::size_t i = 0; i < n; ++i, ++e) {
          rows[e] = static_cast<Index>(j * n + i);
          cols[e] = static_cast<Index>(xvar(j, i));
        }
      }
      return true;
    }
    if (!evaluate(w))
      return false;
    std::size_t e = 0;
    for (std::size_t j = 0; j < N; ++j) {
      const double* z = intervals.data() + j * aug;
      if (j > 0) {
        for (std::size_t k = 0; k < n * n; ++k)
          values[e++] = z[n + k];
      }
      for (std::size_t k = 0; k < n * m; ++k)
        values[e++] = z[n + n * n + k];
      for (std::size_t i = 0; i < n; ++i)
        values[e++] = -1.0;
    }
    return true;
  }

  bool eval_h(Index, const Number* w, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index, Index* rows, Index* cols, Number* values) override {
    const std::size_t tracked = settings.controlled_states.size();
    std::size_t e = 0;
    for (std::size_t j = 0; j < N; ++j) {
      for (std::size_t k = 0; k < tracked; ++k, ++e) {
        const std::size_t v = xvar(j, settings.controlled_states[k]);
        if (values == nullptr) {
          rows[e] = cols[e] = static_cast<Index>(v);
        } else {
          values[e] = obj_factor * 2.0 * stage_weight(j) * settings.setpoint_error[k];
        }
      }
    }
    for (std::size_t j = 0; j < M; ++j) {
      for (std::size_t i = 0; i < m; ++i, ++e) {
        if (values == nullptr) {
          rows[e] = cols[e] = static_cast<Index>(uvar(j, i));
        } else {
          values[e] = obj_factor * 2.0 * settings.input_change[i] * (j + 1 < M ? 2.0 : 1.0);
        }
      }
    }
    for (std::size_t j = 0; j + 1 < M; ++j) {
      for (std::size_t i = 0; i < m; ++i, ++e) {
        if (values == nullptr) {
          rows[e] = static_cast<Index>(uvar(j + 1, i));
          cols[e] = static_cast<Index>(uvar(j, i));
        } else {
          values[e] = -obj_factor * 2.0 * settings.input_change[i];
        }
      }
    }
    if (!exact_hessian())
      return true;
    // Duplicate positions (intervals sharing the last move) are added by Ipopt.
    if (values == nullptr) {
      for (std::size_t j = 0; j < N; ++j) {
        const std::size_t p = interval_states(j) + m;
        for (std::size_t r = 0; r < p; ++r) {
          for (std::size_t c = 0; c <= r; ++c, ++e) {
            const std::size_t a = interval_variable(j, r);
            const std::size_t b = interval_variable(j, c);
            rows[e] = static_cast<Index>(std::max(a, b));
            cols[e] = static_cast<Index>(std::min(a, b));
          }
        }
      }
      return true;
    }
    if (!evaluate(w))
      return false;
    for (std::size_t j = 0; j < N; ++j) {
      const std::size_t p = interval_states(j) + m;
      // The differenced curvature perturbs the interval's variables: next to a region where the
      // model is not finite, the perturbed integration can fail where the point itself did not.
      // Ipopt cannot back off from a failed Hessian (it ends with Invalid_Number_Detected), so
      // that interval's block is left out instead: its Gauss-Newton approximation.
      bool curved = true;
      try {
        interval_curvature(j, w, lambda);
      } catch (const std::exception&) {
        curved = false;
      }
      for (std::size_t r = 0; r < p; ++r) {
        for (std::size_t c = 0; c <= r; ++c, ++e)
          values[e] = curved ? curvature[r * p + c] : 0.0;
      }
    }
    return true;
  }

  // A cold start (a constant guess) takes Ipopt's defaults. A warm start (a shifted plan, already
  // nearly optimal) starts with a small barrier parameter and leaves the guess where it is:
  // about a third of the iterations on the paper's CSTR (docs/performance.md#nmpc).
  void set_start_options() {
    auto& options = *app->Options();
    options.SetNumericValue("mu_init", warm ? 1e-6 : 0.1);
    options.SetNumericValue("bound_push", warm ? 1e-6 : 1e-2);
    options.SetNumericValue("bound_frac", warm ? 1e-6 : 1e-2);
  }

  void finalize_solution(Ipopt::SolverReturn, Index nv, const Number* w, const Number* zl,
                         const Number* zu, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    std::copy(w, w + nv, candidate.begin());
    std::copy(zl, zl + M * m, candidate_z_lower.begin());
    std::copy(zu, zu + M * m, candidate_z_upper.begin());
  }

  ShootingSettings settings;
  const Plant& plant;
  detail::VariationalSystem system;
  std::unique_ptr<Integrator> integrator;
  std::size_t n, m, N, M;
  double t0 = 0.0;
  std::vector<double> x0, u_previous, setpoints, disturbances, parameters, lower, upper;
  std::vector<double> guess, solution, candidate;
  std::vector<double> z_lower, z_upper, candidate_z_lower, candidate_z_upper;
  std::vector<double> evaluated_at, intervals;
  // Work space of interval_curvature(): curvature_base holds the weighted sensitivities at the
  // point (first half) and at the perturbed one (second half).
  std::vector<double> perturbed_state, perturbed_inputs, perturbed_interval, curvature_base,
      curvature;
  bool has_evaluation = false;
  /// Why the last failed evaluation of this solve failed; empty if none did.
  std::string evaluation_error;
  bool solved_once = false;
  bool warm = false;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
};

namespace {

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

}  // namespace

ShootingSolver::ShootingSolver(const Plant& model, ShootingSettings settings) {
  // Ipopt's SmartPtr counts references to the TNLP; the extra one held here keeps it alive
  // until this destructor, whatever Ipopt does with its own.
  auto* impl = new Impl(model, std::move(settings));
  impl->AddRef(nullptr);
  impl_.reset(impl);
}

ShootingSolver::~ShootingSolver() {
  Impl* impl = impl_.release();
  impl->app = nullptr;
  impl->ReleaseRef(nullptr);
  if (impl->ReferenceCount() == 0)
    delete impl;
}

const ShootingSettings& ShootingSolver::settings() const {
  return impl_->settings;
}
std::size_t ShootingSolver::horizon() const {
  return impl_->N;
}
std::size_t ShootingSolver::control_horizon() const {
  return impl_->M;
}
double& ShootingSolver::start_time() {
  return impl_->t0;
}
std::span<double> ShootingSolver::initial_state() {
  return impl_->x0;
}
std::span<double> ShootingSolver::previous_inputs() {
  return impl_->u_previous;
}
std::span<double> ShootingSolver::setpoints() {
  return impl_->setpoints;
}
std::span<double> ShootingSolver::disturbances() {
  return impl_->disturbances;
}
std::span<double> ShootingSolver::parameters() {
  return impl_->parameters;
}
std::span<double> ShootingSolver::input_lower() {
  return impl_->lower;
}
std::span<double> ShootingSolver::input_upper() {
  return impl_->upper;
}
std::span<double> ShootingSolver::inputs() {
  return std::span<double>(impl_->solution).first(impl_->M * impl_->m);
}
std::span<double> ShootingSolver::states() {
  return std::span<double>(impl_->solution).subspan(impl_->M * impl_->m);
}
std::span<const double> ShootingSolver::input_lower_multipliers() const {
  return impl_->z_lower;
}
std::span<const double> ShootingSolver::input_upper_multipliers() const {
  return impl_->z_upper;
}

void ShootingSolver::guess_constant() {
  Impl& p = *impl_;
  p.warm = false;
  for (std::size_t j = 0; j < p.M; ++j)
    std::copy(p.u_previous.begin(), p.u_previous.end(), p.solution.begin() + p.uvar(j, 0));
  for (std::size_t j = 0; j < p.N; ++j)
    std::copy(p.x0.begin(), p.x0.end(), p.solution.begin() + p.xvar(j, 0));
}

void ShootingSolver::guess_shifted(std::size_t steps) {
  Impl& p = *impl_;
  p.warm = true;
  auto shift_rows = [steps](std::span<double> rows, std::size_t count, std::size_t width) {
    for (std::size_t j = 0; j < count; ++j) {
      const std::size_t from = std::min(j + steps, count - 1);
      std::copy(rows.begin() + from * width, rows.begin() + (from + 1) * width,
                rows.begin() + j * width);
    }
  };
  shift_rows(inputs(), p.M, p.m);
  shift_rows(states(), p.N, p.n);
}

SolveOutcome ShootingSolver::solve() {
  Impl& p = *impl_;
  p.guess = p.solution;
  p.has_evaluation = false;
  p.evaluation_error.clear();
  SolveOutcome outcome;
  Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
  try {
    const std::lock_guard lock(mumps_lock());
    p.set_start_options();
    status = p.solved_once ? p.app->ReOptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(&p))
                           : p.app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(&p));
    p.solved_once = true;
  } catch (const std::exception& e) {
    outcome.message = e.what();
    return outcome;
  }
  outcome.status = status_of(status);
  outcome.message = ipopt_status_text(static_cast<int>(status));
  if (outcome.status != SolveStatus::solved && !p.evaluation_error.empty())
    outcome.message += fmt::format("; the last failed evaluation: {}", p.evaluation_error);
  if (auto stats = p.app->Statistics(); Ipopt::IsValid(stats)) {
    outcome.iterations = static_cast<std::size_t>(stats->IterationCount());
    outcome.objective = stats->FinalObjective();
    double kkt = 0.0;
    stats->Infeasibilities(outcome.dual_infeasibility, outcome.constraint_violation,
                           outcome.complementarity, kkt);
  }
  if (outcome.status == SolveStatus::solved) {
    p.solution = p.candidate;
    p.z_lower = p.candidate_z_lower;
    p.z_upper = p.candidate_z_upper;
  } else {
    p.solution = p.guess;
  }
  return outcome;
}

}  // namespace gs
