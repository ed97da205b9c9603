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
  node.fail(fmt::format("expected gauss_newton, exact or limited_memory, got '{}'", name));
}

// The transcribed problem, the backend that solves it, and the plan it solves from and into.
struct ShootingSolver::Impl {
  Impl(const Plant& model, ShootingSettings settings)
      : problem(model, std::move(settings)),
        backend(detail::make_ipopt_shooting_backend(problem)),
        plan(problem.variable_count(), 0.0),
        z_lower(problem.control_horizon() * problem.input_count(), 0.0),
        z_upper(z_lower.size(), 0.0) {}

  std::span<double> inputs() {
    return std::span<double>(plan).first(problem.control_horizon() * problem.input_count());
  }
  std::span<double> states() {
    return std::span<double>(plan).subspan(problem.control_horizon() * problem.input_count());
  }

  // Declared first, destroyed last: the backend refers to it.
  detail::ShootingTranscription problem;
  std::unique_ptr<detail::ShootingBackend> backend;
  std::vector<double> plan;
  std::vector<double> z_lower, z_upper;
  bool warm = false;
};

ShootingSolver::ShootingSolver(const Plant& model, ShootingSettings settings)
    : impl_(std::make_unique<Impl>(model, std::move(settings))) {}

ShootingSolver::~ShootingSolver() = default;

const ShootingSettings& ShootingSolver::settings() const {
  return impl_->problem.settings();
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

void ShootingSolver::guess_constant() {
  Impl& p = *impl_;
  p.warm = false;
  detail::ShootingTranscription& problem = p.problem;
  for (std::size_t j = 0; j < problem.control_horizon(); ++j)
    std::ranges::copy(problem.previous_inputs(), p.plan.begin() + problem.input_variable(j, 0));
  for (std::size_t j = 0; j < problem.horizon(); ++j)
    std::ranges::copy(problem.initial_state(), p.plan.begin() + problem.state_variable(j, 0));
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
}

SolveOutcome ShootingSolver::solve() {
  Impl& p = *impl_;
  // The caller may have changed the problem's data since the intervals were last integrated.
  p.problem.forget_evaluation();
  return p.backend->solve(p.plan, p.z_lower, p.z_upper, p.warm);
}

}  // namespace gs
