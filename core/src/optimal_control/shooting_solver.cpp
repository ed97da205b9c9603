#include "gainsched/optimal_control/shooting_solver.hpp"

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "optimal_control/shooting_backend.hpp"
#include "optimal_control/shooting_transcription.hpp"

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

HessianApproximation parse_hessian_approximation(const ConfigNode& node) {
  const std::string name = node.as_string();
  if (name == "gauss_newton")
    return HessianApproximation::gauss_newton;
  if (name == "exact")
    return HessianApproximation::exact;
  if (name == "limited_memory")
    return HessianApproximation::limited_memory;
  if (name == "auto")
    return HessianApproximation::automatic;
  node.fail(fmt::format("expected gauss_newton, exact, limited_memory or auto, got '{}'", name));
}

namespace {

// The settings of the problem solved first: under `auto`, Gauss-Newton with a short limit.
ShootingSettings first_attempt(ShootingSettings settings) {
  if (settings.hessian == HessianApproximation::automatic) {
    settings.hessian = HessianApproximation::gauss_newton;
    settings.max_iterations = std::min(settings.max_iterations, kAutoGaussNewtonIterations);
  }
  return settings;
}

ShootingSettings exact_attempt(ShootingSettings settings) {
  settings.hessian = HessianApproximation::exact;
  return settings;
}

}  // namespace

HardConstraints parse_hard_constraints(const ConfigNode& node) {
  const std::string name = node.as_string();
  if (name == "penalty")
    return HardConstraints::penalty;
  if (name == "exact")
    return HardConstraints::exact;
  node.fail(fmt::format("expected penalty or exact, got '{}'", name));
}

// The transcribed problem, the backend that solves it, and the plan it solves from and into.
struct ShootingSolver::Impl {
  Impl(const Plant& model, ShootingSettings settings)
      : requested(std::move(settings)),
        problem(model, first_attempt(requested)),
        backend(detail::make_ipopt_shooting_backend(problem)),
        plan(problem.variable_count(), 0.0),
        z_lower(problem.control_horizon() * problem.input_count(), 0.0),
        z_upper(z_lower.size(), 0.0) {
    if (requested.hessian == HessianApproximation::automatic) {
      exact_problem =
          std::make_unique<detail::ShootingTranscription>(model, exact_attempt(requested));
      exact_backend = detail::make_ipopt_shooting_backend(*exact_problem);
      start.assign(plan.size(), 0.0);
    }
  }

  // The exact problem takes the first one's data, then solves from the plan both started from.
  SolveOutcome solve_exactly(const SolveOutcome* first) {
    detail::ShootingTranscription& e = *exact_problem;
    e.start_time() = problem.start_time();
    const auto copy = [](std::span<double> from, std::span<double> to) {
      std::copy(from.begin(), from.end(), to.begin());
    };
    copy(problem.initial_state(), e.initial_state());
    copy(problem.previous_inputs(), e.previous_inputs());
    copy(problem.setpoints(), e.setpoints());
    copy(problem.disturbances(), e.disturbances());
    copy(problem.parameters(), e.parameters());
    copy(problem.input_lower(), e.input_lower());
    copy(problem.input_upper(), e.input_upper());
    // The steady-state target's terms too: without them the exact Hessian's attempt solved the
    // problem without a target (x_s = u_s = 0, P = 0, rho = 0).
    copy(problem.target_state(), e.target_state());
    copy(problem.target_inputs(), e.target_inputs());
    copy(problem.terminal_matrix(), e.terminal_matrix());
    copy(problem.target_input_weight(), e.target_input_weight());
    e.forget_evaluation();
    if (first != nullptr)
      std::copy(start.begin(), start.end(), plan.begin());
    SolveOutcome outcome = exact_backend->solve(plan, z_lower, z_upper, warm);
    if (first != nullptr) {
      outcome.iterations += first->iterations;
      outcome.exact_fallback = true;
      // Where Gauss-Newton has just failed, the next solves (from nearby plans) would mostly fail
      // too: they go to the exact Hessian at once, and Gauss-Newton is tried again after them.
      exact_solves_left = kAutoExactSolves;
    }
    return outcome;
  }

  std::span<double> inputs() {
    return std::span<double>(plan).first(problem.control_horizon() * problem.input_count());
  }
  std::span<double> states() {
    return std::span<double>(plan).subspan(problem.control_horizon() * problem.input_count(),
                                           problem.horizon() * problem.state_count());
  }

  ShootingSettings requested;
  // Declared first, destroyed last: the backend refers to it.
  detail::ShootingTranscription problem;
  std::unique_ptr<detail::ShootingBackend> backend;
  std::vector<double> plan;
  std::vector<double> z_lower, z_upper;
  bool warm = false;
  // HessianApproximation::automatic: the exact Hessian's problem and solver, and the plan the
  // Gauss-Newton attempt started from.
  std::unique_ptr<detail::ShootingTranscription> exact_problem;
  std::unique_ptr<detail::ShootingBackend> exact_backend;
  std::vector<double> start;
  std::size_t exact_solves_left = 0;
};

ShootingSolver::ShootingSolver(const Plant& model, ShootingSettings settings)
    : impl_(std::make_unique<Impl>(model, std::move(settings))) {}

ShootingSolver::~ShootingSolver() = default;

const ShootingSettings& ShootingSolver::settings() const {
  return impl_->requested;
}
std::size_t ShootingSolver::horizon() const {
  return impl_->problem.horizon();
}
std::size_t ShootingSolver::control_horizon() const {
  return impl_->problem.control_horizon();
}
double& ShootingSolver::start_time() {
  return impl_->problem.start_time();
}
std::span<double> ShootingSolver::initial_state() {
  return impl_->problem.initial_state();
}
std::span<double> ShootingSolver::previous_inputs() {
  return impl_->problem.previous_inputs();
}
std::span<double> ShootingSolver::setpoints() {
  return impl_->problem.setpoints();
}
std::span<double> ShootingSolver::disturbances() {
  return impl_->problem.disturbances();
}
std::span<double> ShootingSolver::parameters() {
  return impl_->problem.parameters();
}
std::span<double> ShootingSolver::input_lower() {
  return impl_->problem.input_lower();
}
std::span<double> ShootingSolver::input_upper() {
  return impl_->problem.input_upper();
}
std::span<double> ShootingSolver::target_state() {
  return impl_->problem.target_state();
}
std::span<double> ShootingSolver::target_inputs() {
  return impl_->problem.target_inputs();
}
std::span<double> ShootingSolver::terminal_matrix() {
  return impl_->problem.terminal_matrix();
}
std::span<double> ShootingSolver::target_input_weight() {
  return impl_->problem.target_input_weight();
}
std::span<double> ShootingSolver::inputs() {
  return impl_->inputs();
}
std::span<double> ShootingSolver::states() {
  return impl_->states();
}
std::span<const double> ShootingSolver::input_lower_multipliers() const {
  return impl_->z_lower;
}
std::span<const double> ShootingSolver::input_upper_multipliers() const {
  return impl_->z_upper;
}
std::size_t ShootingSolver::active_slacks() const {
  return impl_->problem.active_slacks(impl_->plan);
}
double ShootingSolver::largest_slack() const {
  return impl_->problem.largest_slack(impl_->plan);
}

void ShootingSolver::guess_constant() {
  Impl& p = *impl_;
  p.warm = false;
  p.exact_solves_left = 0;
  detail::ShootingTranscription& problem = p.problem;
  for (std::size_t j = 0; j < problem.control_horizon(); ++j)
    std::ranges::copy(problem.previous_inputs(), p.plan.begin() + problem.input_variable(j, 0));
  for (std::size_t j = 0; j < problem.horizon(); ++j)
    std::ranges::copy(problem.initial_state(), p.plan.begin() + problem.state_variable(j, 0));
  problem.fit_slacks(p.plan);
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
  shift_rows(p.inputs(), p.problem.control_horizon(), p.problem.input_count());
  shift_rows(p.states(), p.problem.horizon(), p.problem.state_count());
  p.problem.fit_slacks(p.plan);
}

SolveOutcome ShootingSolver::solve() {
  Impl& p = *impl_;
  // The caller may have changed the problem's data since the intervals were last integrated.
  p.problem.forget_evaluation();
  if (!p.exact_backend)
    return p.backend->solve(p.plan, p.z_lower, p.z_upper, p.warm);
  if (p.exact_solves_left > 0) {
    --p.exact_solves_left;
    return p.solve_exactly(nullptr);
  }
  std::copy(p.plan.begin(), p.plan.end(), p.start.begin());
  const SolveOutcome first = p.backend->solve(p.plan, p.z_lower, p.z_upper, p.warm);
  return first.status == SolveStatus::solved ? first : p.solve_exactly(&first);
}

}  // namespace gs
