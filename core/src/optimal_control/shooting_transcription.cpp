#include "optimal_control/shooting_transcription.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <string>

#include <fmt/format.h>

#include "gainsched/error.hpp"
#include "gainsched/own_solver_plant.hpp"
#include "optimal_control/constraint_bounds.hpp"

namespace gs {

void refuse_without_derivatives(const Plant& model) {
  if (const std::string reason = missing_derivatives_reason(model); !reason.empty()) {
    throw ConfigError(
        fmt::format("multiple shooting needs the plant's derivatives (the variational equations "
                    "of every shooting interval use df/dx and df/du), and this plant has none: {}",
                    reason));
  }
}

}  // namespace gs

namespace gs::detail {

ShootingTranscription::ShootingTranscription(const Plant& model, ShootingSettings settings)
    : settings_(std::move(settings)),
      plant_(model),
      system_(model),
      n_(model.state_count()),
      m_(model.input_count()),
      N_(settings_.horizon),
      M_(settings_.control_horizon == 0 ? settings_.horizon : settings_.control_horizon),
      analytic_jacobians_(model.has_jacobian() && model.has_input_jacobian()) {
  // Checked before anything asks the plant for a derivative: an own-solver plant answers NaN.
  refuse_without_derivatives(model);
  if (N_ == 0)
    throw ConfigError("the horizon must be at least 1 control interval");
  if (M_ > N_) {
    throw ConfigError(
        fmt::format("the control horizon ({}) is longer than the horizon ({})", M_, N_));
  }
  if (!(settings_.dt > 0.0))
    throw ConfigError(fmt::format("the control interval dt = {} is not positive", settings_.dt));
  const std::size_t tracked = settings_.controlled_states.size();
  if (settings_.setpoint_error.size() != tracked || settings_.input_change.size() != m_) {
    throw ConfigError(
        fmt::format("expected {} setpoint-error weights and {} input-change weights, got {} and {}",
                    tracked, m_, settings_.setpoint_error.size(), settings_.input_change.size()));
  }
  for (std::size_t s_index : settings_.controlled_states) {
    if (s_index >= n_)
      throw ConfigError(fmt::format("tracked state index {} is not below {}", s_index, n_));
  }
  integrator_ = make_integrator(system_, settings_.integrator);
  if (exact_hessian() && !analytic_jacobians_) {
    perturbed_state_.assign(n_, 0.0);
    perturbed_inputs_.assign(m_, 0.0);
    perturbed_interval_.assign(system_.augmented_size(), 0.0);
    curvature_base_.assign(2 * (n_ + m_), 0.0);
  } else if (exact_hessian()) {
    using Layout = SecondOrderVariationalSystem::Layout;
    weighted_system_ = std::make_unique<SecondOrderVariationalSystem>(model, Layout::weighted);
    full_system_ = std::make_unique<SecondOrderVariationalSystem>(model, Layout::full);
    weighted_integrator_ = make_integrator(*weighted_system_, settings_.integrator);
    full_integrator_ = make_integrator(*full_system_, settings_.integrator);
    adjoint_start_.assign(n_, 0.0);
    weighted_interval_.assign(weighted_system_->augmented_size(), 0.0);
    full_interval_.assign(full_system_->augmented_size(), 0.0);
  }
  x0_.assign(n_, 0.0);
  u_previous_ = model.nominal_inputs();
  setpoints_.assign(N_ * tracked, 0.0);
  const std::size_t nd = model.disturbance_count();
  disturbances_.assign(N_ * nd, 0.0);
  for (std::size_t j = 0; j < N_; ++j) {
    for (std::size_t i = 0; i < nd; ++i)
      disturbances_[j * nd + i] = model.disturbances()[i].nominal;
  }
  parameters_ = model.default_parameters();
  input_lower_.resize(M_ * m_);
  input_upper_.resize(M_ * m_);
  for (std::size_t j = 0; j < M_; ++j) {
    for (std::size_t i = 0; i < m_; ++i) {
      input_lower_[input_variable(j, i)] = model.inputs()[i].lower;
      input_upper_[input_variable(j, i)] = model.inputs()[i].upper;
    }
  }
  target_state_.assign(n_, 0.0);
  target_inputs_.assign(m_, 0.0);
  terminal_matrix_.assign(n_ * n_, 0.0);
  target_input_weight_.assign(m_, 0.0);
  add_constraints();
  jacobian_structure_ = make_jacobian_structure();
  hessian_structure_ = make_hessian_structure();
  evaluated_at_.assign(variable_count(), 0.0);
  intervals_.assign(N_ * system_.augmented_size(), 0.0);
  curvature_.assign((n_ + m_) * (n_ + m_), 0.0);
}

std::size_t ShootingTranscription::interval_variable(std::size_t j, std::size_t c) const {
  const std::size_t states = interval_states(j);
  return c < states ? state_variable(j - 1, c) : input_variable(move_of(j), c - states);
}

void ShootingTranscription::variable_bounds(std::span<double> lower, std::span<double> upper,
                                            double no_bound) const {
  std::copy(input_lower_.begin(), input_lower_.end(), lower.begin());
  std::copy(input_upper_.begin(), input_upper_.end(), upper.begin());
  for (std::size_t j = 0; j < N_; ++j) {
    for (std::size_t i = 0; i < n_; ++i) {
      const auto& info = plant_.states()[i];
      lower[state_variable(j, i)] = std::max(
          settings_.state_bounds ? std::max(info.lower, -no_bound) : -no_bound, state_lower_[i]);
      upper[state_variable(j, i)] = std::min(
          settings_.state_bounds ? std::min(info.upper, no_bound) : no_bound, state_upper_[i]);
    }
  }
  for (std::size_t e = 0; e < slacks_.size(); ++e) {
    lower[slack_variable(e)] = 0.0;
    upper[slack_variable(e)] = no_bound;
  }
}

void ShootingTranscription::add_constraints() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  state_lower_.assign(n_, -inf);
  state_upper_.assign(n_, inf);
  const bool exact = settings_.hard_constraints == HardConstraints::exact;
  for (const Constraint& c : settings_.constraints) {
    if (c.kind == ConstrainedKind::output)
      continue;
    check_constraint_index(c, n_, m_);
    if (c.kind == ConstrainedKind::input) {
      tighten_input_bounds(c, m_, input_lower_, input_upper_);
      for (std::size_t j = 0; c.max_rate && j < M_; ++j)
        move_rows_.push_back({j, c.index, *c.max_rate});
      continue;
    }
    if (c.hard && exact) {
      state_lower_[c.index] = std::max(state_lower_[c.index], c.min.value_or(-inf));
      state_upper_[c.index] = std::min(state_upper_[c.index], c.max.value_or(inf));
      continue;
    }
    const double linear = c.hard ? settings_.constraint_penalty : settings_.soft_constraint_penalty;
    const double quadratic = c.hard ? 0.0 : settings_.soft_constraint_penalty;
    for (std::size_t j = 0; j < N_; ++j) {
      if (c.min)
        slacks_.push_back({state_variable(j, c.index), *c.min, true, linear, quadratic});
      if (c.max)
        slacks_.push_back({state_variable(j, c.index), *c.max, false, linear, quadratic});
    }
  }
}

void ShootingTranscription::constraint_bounds(std::span<double> lower, std::span<double> upper,
                                              double no_bound) const {
  std::fill(lower.begin(), lower.begin() + static_cast<std::ptrdiff_t>(N_ * n_), 0.0);
  std::fill(upper.begin(), upper.begin() + static_cast<std::ptrdiff_t>(N_ * n_), 0.0);
  std::size_t row = N_ * n_;
  for (const Slack& slack : slacks_) {
    lower[row] = slack.lower ? slack.limit : -no_bound;
    upper[row] = slack.lower ? no_bound : slack.limit;
    ++row;
  }
  for (const MoveRow& move : move_rows_) {
    const double centre = move.move == 0 ? u_previous_[move.input] : 0.0;
    lower[row] = centre - move.max_rate;
    upper[row] = centre + move.max_rate;
    ++row;
  }
}

void ShootingTranscription::fit_slacks(std::span<double> w) const {
  for (std::size_t e = 0; e < slacks_.size(); ++e) {
    const Slack& slack = slacks_[e];
    const double x = w[slack.state_variable];
    w[slack_variable(e)] = std::max(0.0, slack.lower ? slack.limit - x : x - slack.limit);
  }
}

std::size_t ShootingTranscription::active_slacks(std::span<const double> w) const {
  std::size_t active = 0;
  for (std::size_t e = 0; e < slacks_.size(); ++e) {
    if (w[slack_variable(e)] > 1e-6 * std::max(1.0, std::abs(slacks_[e].limit)))
      ++active;
  }
  return active;
}

double ShootingTranscription::largest_slack(std::span<const double> w) const {
  double largest = 0.0;
  for (std::size_t e = 0; e < slacks_.size(); ++e)
    largest = std::max(largest, w[slack_variable(e)]);
  return largest;
}

double ShootingTranscription::objective(std::span<const double> w) const {
  const std::size_t tracked = settings_.controlled_states.size();
  double sum = 0.0;
  for (std::size_t j = 0; j < N_; ++j) {
    for (std::size_t k = 0; k < tracked; ++k) {
      const double e =
          setpoints_[j * tracked + k] - w[state_variable(j, settings_.controlled_states[k])];
      sum += stage_weight(j) * settings_.setpoint_error[k] * e * e;
    }
  }
  for (std::size_t j = 0; j < M_; ++j) {
    for (std::size_t i = 0; i < m_; ++i) {
      const double before = j == 0 ? u_previous_[i] : w[input_variable(j - 1, i)];
      const double change = w[input_variable(j, i)] - before;
      sum += settings_.input_change[i] * change * change;
    }
  }
  for (std::size_t e = 0; e < slacks_.size(); ++e) {
    const double slack = w[slack_variable(e)];
    sum += slacks_[e].linear * slack + slacks_[e].quadratic * slack * slack;
  }
  return settings_.target_terms ? sum + target_objective(w) : sum;
}

double ShootingTranscription::target_objective(std::span<const double> w) const {
  double sum = 0.0;
  for (std::size_t r = 0; r < n_; ++r) {
    const double er = w[state_variable(N_ - 1, r)] - target_state_[r];
    for (std::size_t c = 0; c < n_; ++c)
      sum += er * terminal_matrix_[r * n_ + c] * (w[state_variable(N_ - 1, c)] - target_state_[c]);
  }
  for (std::size_t j = 0; j < M_; ++j) {
    for (std::size_t i = 0; i < m_; ++i) {
      const double e = w[input_variable(j, i)] - target_inputs_[i];
      sum += target_move_count(j) * target_input_weight_[i] * e * e;
    }
  }
  return sum;
}

void ShootingTranscription::add_target_gradient(std::span<const double> w,
                                                std::span<double> gradient) const {
  for (std::size_t r = 0; r < n_; ++r) {
    double sum = 0.0;
    for (std::size_t c = 0; c < n_; ++c)
      sum += terminal_matrix_[r * n_ + c] * (w[state_variable(N_ - 1, c)] - target_state_[c]);
    gradient[state_variable(N_ - 1, r)] += 2.0 * sum;
  }
  for (std::size_t j = 0; j < M_; ++j) {
    for (std::size_t i = 0; i < m_; ++i) {
      gradient[input_variable(j, i)] += 2.0 * target_move_count(j) * target_input_weight_[i] *
                                        (w[input_variable(j, i)] - target_inputs_[i]);
    }
  }
}

void ShootingTranscription::append_target_structure(std::vector<SparseEntry>& entries) const {
  for (std::size_t r = 0; r < n_; ++r) {
    for (std::size_t c = 0; c <= r; ++c)
      entries.push_back({state_variable(N_ - 1, r), state_variable(N_ - 1, c)});
  }
  for (std::size_t j = 0; j < M_; ++j) {
    for (std::size_t i = 0; i < m_; ++i)
      entries.push_back({input_variable(j, i), input_variable(j, i)});
  }
}

void ShootingTranscription::target_hessian_values(double objective_factor, std::span<double> values,
                                                  std::size_t& e) const {
  for (std::size_t r = 0; r < n_; ++r) {
    for (std::size_t c = 0; c <= r; ++c)
      values[e++] =
          objective_factor * (terminal_matrix_[r * n_ + c] + terminal_matrix_[c * n_ + r]);
  }
  for (std::size_t j = 0; j < M_; ++j) {
    for (std::size_t i = 0; i < m_; ++i)
      values[e++] = objective_factor * 2.0 * target_move_count(j) * target_input_weight_[i];
  }
}

void ShootingTranscription::objective_gradient(std::span<const double> w,
                                               std::span<double> gradient) const {
  std::fill(gradient.begin(), gradient.end(), 0.0);
  const std::size_t tracked = settings_.controlled_states.size();
  for (std::size_t j = 0; j < N_; ++j) {
    for (std::size_t k = 0; k < tracked; ++k) {
      const std::size_t v = state_variable(j, settings_.controlled_states[k]);
      gradient[v] -= 2.0 * stage_weight(j) * settings_.setpoint_error[k] *
                     (setpoints_[j * tracked + k] - w[v]);
    }
  }
  for (std::size_t j = 0; j < M_; ++j) {
    for (std::size_t i = 0; i < m_; ++i) {
      const double before = j == 0 ? u_previous_[i] : w[input_variable(j - 1, i)];
      const double change = 2.0 * settings_.input_change[i] * (w[input_variable(j, i)] - before);
      gradient[input_variable(j, i)] += change;
      if (j > 0)
        gradient[input_variable(j - 1, i)] -= change;
    }
  }
  for (std::size_t e = 0; e < slacks_.size(); ++e)
    gradient[slack_variable(e)] =
        slacks_[e].linear + 2.0 * slacks_[e].quadratic * w[slack_variable(e)];
  if (settings_.target_terms)
    add_target_gradient(w, gradient);
}

void ShootingTranscription::integrate(std::span<const double> w) {
  if (has_evaluation_ && std::memcmp(w.data(), evaluated_at_.data(), w.size_bytes()) == 0)
    return;
  has_evaluation_ = false;
  const std::size_t aug = system_.augmented_size();
  const std::size_t nd = plant_.disturbance_count();
  for (std::size_t j = 0; j < N_; ++j) {
    const std::span<double> z(intervals_.data() + j * aug, aug);
    system_.start(j == 0 ? std::span<const double>(x0_) : w.subspan(state_variable(j - 1, 0), n_),
                  z);
    const PlantInputs held{w.subspan(input_variable(move_of(j), 0), m_),
                           std::span<const double>(disturbances_.data() + j * nd, nd), parameters_};
    integrator_->reset();
    integrator_->advance(held, t0_ + static_cast<double>(j) * settings_.dt, settings_.dt, z);
  }
  std::copy(w.begin(), w.end(), evaluated_at_.begin());
  has_evaluation_ = true;
}

void ShootingTranscription::constraints(std::span<const double> w, std::span<double> g) {
  integrate(w);
  const std::size_t aug = system_.augmented_size();
  for (std::size_t j = 0; j < N_; ++j) {
    for (std::size_t i = 0; i < n_; ++i)
      g[j * n_ + i] = intervals_[j * aug + i] - w[state_variable(j, i)];
  }
  std::size_t row = N_ * n_;
  for (std::size_t e = 0; e < slacks_.size(); ++e) {
    const double x = w[slacks_[e].state_variable];
    g[row++] = slacks_[e].lower ? x + w[slack_variable(e)] : x - w[slack_variable(e)];
  }
  for (const MoveRow& move : move_rows_) {
    const double u = w[input_variable(move.move, move.input)];
    g[row++] = move.move == 0 ? u : u - w[input_variable(move.move - 1, move.input)];
  }
}

// Row j n + i is F_i of interval j: its entries are d/dx_j (from j = 1 on, column by column),
// d/du_{move_of(j)} and the -1 of x_{j+1}, in the column-major order of the sensitivities.
std::vector<SparseEntry> ShootingTranscription::make_jacobian_structure() const {
  std::vector<SparseEntry> entries;
  entries.reserve(N_ * n_ + (N_ - 1) * n_ * n_ + N_ * n_ * m_);
  for (std::size_t j = 0; j < N_; ++j) {
    for (std::size_t c = 0; c < n_ && j > 0; ++c) {
      for (std::size_t i = 0; i < n_; ++i)
        entries.push_back({j * n_ + i, state_variable(j - 1, c)});
    }
    for (std::size_t c = 0; c < m_; ++c) {
      for (std::size_t i = 0; i < n_; ++i)
        entries.push_back({j * n_ + i, input_variable(move_of(j), c)});
    }
    for (std::size_t i = 0; i < n_; ++i)
      entries.push_back({j * n_ + i, state_variable(j, i)});
  }
  std::size_t row = N_ * n_;
  for (std::size_t e = 0; e < slacks_.size(); ++e) {
    entries.push_back({row, slacks_[e].state_variable});
    entries.push_back({row++, slack_variable(e)});
  }
  for (const MoveRow& move : move_rows_) {
    entries.push_back({row, input_variable(move.move, move.input)});
    if (move.move > 0)
      entries.push_back({row, input_variable(move.move - 1, move.input)});
    ++row;
  }
  return entries;
}

void ShootingTranscription::jacobian_values(std::span<const double> w, std::span<double> values) {
  integrate(w);
  const std::size_t aug = system_.augmented_size();
  std::size_t e = 0;
  for (std::size_t j = 0; j < N_; ++j) {
    const double* z = intervals_.data() + j * aug;
    if (j > 0) {
      for (std::size_t k = 0; k < n_ * n_; ++k)
        values[e++] = z[n_ + k];
    }
    for (std::size_t k = 0; k < n_ * m_; ++k)
      values[e++] = z[n_ + n_ * n_ + k];
    for (std::size_t i = 0; i < n_; ++i)
      values[e++] = -1.0;
  }
  for (const Slack& slack : slacks_) {
    values[e++] = 1.0;
    values[e++] = slack.lower ? 1.0 : -1.0;
  }
  for (const MoveRow& move : move_rows_) {
    values[e++] = 1.0;
    if (move.move > 0)
      values[e++] = -1.0;
  }
}

std::vector<SparseEntry> ShootingTranscription::make_hessian_structure() const {
  std::vector<SparseEntry> entries;
  for (std::size_t j = 0; j < N_; ++j) {
    for (std::size_t s_index : settings_.controlled_states) {
      const std::size_t v = state_variable(j, s_index);
      entries.push_back({v, v});
    }
  }
  for (std::size_t j = 0; j < M_; ++j) {
    for (std::size_t i = 0; i < m_; ++i)
      entries.push_back({input_variable(j, i), input_variable(j, i)});
  }
  for (std::size_t j = 0; j + 1 < M_; ++j) {
    for (std::size_t i = 0; i < m_; ++i)
      entries.push_back({input_variable(j + 1, i), input_variable(j, i)});
  }
  for (std::size_t e = 0; e < slacks_.size(); ++e) {
    if (slacks_[e].quadratic > 0.0)
      entries.push_back({slack_variable(e), slack_variable(e)});
  }
  if (settings_.target_terms)
    append_target_structure(entries);
  if (!exact_hessian())
    return entries;
  // Intervals sharing the last move repeat its positions.
  for (std::size_t j = 0; j < N_; ++j) {
    const std::size_t p = interval_states(j) + m_;
    for (std::size_t r = 0; r < p; ++r) {
      for (std::size_t c = 0; c <= r; ++c) {
        const std::size_t a = interval_variable(j, r);
        const std::size_t b = interval_variable(j, c);
        entries.push_back({std::max(a, b), std::min(a, b)});
      }
    }
  }
  return entries;
}

// g_c = sum_i lambda_i dF_i/dv_c of interval j at its variables v (x_j, u), from the
// sensitivities in z.
void ShootingTranscription::weighted_sensitivities(std::size_t j, const double* z,
                                                   std::span<const double> lambda,
                                                   double* g) const {
  const std::size_t states = interval_states(j);
  for (std::size_t c = 0; c < states + m_; ++c) {
    const double* column = c < states ? z + n_ + c * n_ : z + n_ + n_ * n_ + (c - states) * n_;
    double sum = 0.0;
    for (std::size_t i = 0; i < n_; ++i)
      sum += lambda[j * n_ + i] * column[i];
    g[c] = sum;
  }
}

// The curvature of lambda_j^T F over interval j's variables (symmetrised), into curvature_:
// forward differences of the weighted sensitivities, one integration per variable. For a plant
// without analytic Jacobians: the second-order system's f'' would difference differenced
// Jacobians, whose noise (eps^(1/3) relative) no integrator's error control at rtol 1e-8 meets
// (it shrinks its steps to the step limit: 1e8 derivative calls on a one-state plant).
void ShootingTranscription::differenced_curvature(std::size_t j, std::span<const double> w,
                                                  std::span<const double> lambda) {
  const std::size_t states = interval_states(j);
  const std::size_t p = states + m_;
  const std::size_t nd = plant_.disturbance_count();
  const std::size_t move = move_of(j);
  weighted_sensitivities(j, intervals_.data() + j * system_.augmented_size(), lambda,
                         curvature_base_.data());
  for (std::size_t c = 0; c < p; ++c) {
    const auto u = w.subspan(input_variable(move, 0), m_);
    std::copy(u.begin(), u.end(), perturbed_inputs_.begin());
    if (states > 0) {
      const auto x = w.subspan(state_variable(j - 1, 0), n_);
      std::copy(x.begin(), x.end(), perturbed_state_.begin());
    } else {
      std::copy(x0_.begin(), x0_.end(), perturbed_state_.begin());
    }
    double& v = c < states ? perturbed_state_[c] : perturbed_inputs_[c - states];
    // sqrt(eps) relative: the forward difference's truncation and rounding errors balance.
    const double h = 1.5e-8 * std::max(1.0, std::abs(v));
    v += h;
    system_.start(perturbed_state_, perturbed_interval_);
    const PlantInputs held{perturbed_inputs_,
                           std::span<const double>(disturbances_.data() + j * nd, nd), parameters_};
    integrator_->reset();
    integrator_->advance(held, t0_ + static_cast<double>(j) * settings_.dt, settings_.dt,
                         perturbed_interval_);
    weighted_sensitivities(j, perturbed_interval_.data(), lambda, curvature_base_.data() + p);
    for (std::size_t r = 0; r < p; ++r)
      curvature_[r * p + c] = (curvature_base_[p + r] - curvature_base_[r]) / h;
  }
  for (std::size_t r = 0; r < p; ++r) {
    for (std::size_t c = 0; c < r; ++c) {
      const double mean = 0.5 * (curvature_[r * p + c] + curvature_[c * p + r]);
      curvature_[r * p + c] = curvature_[c * p + r] = mean;
    }
  }
}

// The curvature of lambda_j^T F over interval j's variables (x_j from j = 1 on, then u), into
// curvature_: one integration of the weighted second-order system from (x_j, u), its adjoint
// started at S_x(t + dt)^T lambda_j from the first-order interval integrated at w; where that
// adjoint does not end at lambda_j to 1e-6 (a stiff interval, run against its stable direction),
// one integration of the full system instead.
void ShootingTranscription::interval_curvature(std::size_t j, std::span<const double> w,
                                               std::span<const double> lambda) {
  const std::size_t states = interval_states(j);
  const std::size_t p = states + m_;
  const auto lambda_j = lambda.subspan(j * n_, n_);
  double scale = 0.0;
  for (const double l : lambda_j)
    scale = std::max(scale, std::abs(l));
  if (scale == 0.0) {
    std::fill(curvature_.begin(), curvature_.end(), 0.0);
    return;
  }
  const std::size_t nd = plant_.disturbance_count();
  const auto x = j == 0 ? std::span<const double>(x0_) : w.subspan(state_variable(j - 1, 0), n_);
  const PlantInputs held{w.subspan(input_variable(move_of(j), 0), m_),
                         std::span<const double>(disturbances_.data() + j * nd, nd), parameters_};
  const double t = t0_ + static_cast<double>(j) * settings_.dt;
  const double* first_order = intervals_.data() + j * system_.augmented_size();
  for (std::size_t k = 0; k < n_; ++k) {
    double sum = 0.0;
    for (std::size_t i = 0; i < n_; ++i)
      sum += first_order[n_ + k * n_ + i] * lambda_j[i];
    adjoint_start_[k] = sum;
  }
  weighted_system_->start(x, weighted_interval_, adjoint_start_);
  weighted_integrator_->reset();
  weighted_integrator_->advance(held, t, settings_.dt, weighted_interval_);
  double adjoint_error = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    adjoint_error = std::max(
        adjoint_error,
        std::abs(weighted_interval_[weighted_system_->adjoint_offset() + i] - lambda_j[i]));
  }
  const bool weighted = adjoint_error <= 1e-6 * scale;
  if (!weighted) {
    full_system_->start(x, full_interval_);
    full_integrator_->reset();
    full_integrator_->advance(held, t, settings_.dt, full_interval_);
  }
  // Interval 0's x_0 is data: its variables are the inputs, directions n .. n + m - 1.
  const std::size_t first = n_ - states;
  for (std::size_t r = 0; r < p; ++r) {
    for (std::size_t c = 0; c <= r; ++c) {
      double sum = 0.0;
      if (weighted) {
        sum = weighted_interval_[weighted_system_->second_order_offset(first + r, first + c)];
      } else {
        const double* T =
            full_interval_.data() + full_system_->second_order_offset(first + r, first + c);
        for (std::size_t i = 0; i < n_; ++i)
          sum += lambda_j[i] * T[i];
      }
      curvature_[r * p + c] = curvature_[c * p + r] = sum;
    }
  }
}

void ShootingTranscription::hessian_values(std::span<const double> w, double objective_factor,
                                           std::span<const double> multipliers,
                                           std::span<double> values) {
  std::size_t e = 0;
  for (std::size_t j = 0; j < N_; ++j) {
    for (std::size_t k = 0; k < settings_.controlled_states.size(); ++k)
      values[e++] = objective_factor * 2.0 * stage_weight(j) * settings_.setpoint_error[k];
  }
  for (std::size_t j = 0; j < M_; ++j) {
    for (std::size_t i = 0; i < m_; ++i)
      values[e++] = objective_factor * 2.0 * settings_.input_change[i] * (j + 1 < M_ ? 2.0 : 1.0);
  }
  for (std::size_t j = 0; j + 1 < M_; ++j) {
    for (std::size_t i = 0; i < m_; ++i)
      values[e++] = -objective_factor * 2.0 * settings_.input_change[i];
  }
  for (const Slack& slack : slacks_) {
    if (slack.quadratic > 0.0)
      values[e++] = objective_factor * 2.0 * slack.quadratic;
  }
  if (settings_.target_terms)
    target_hessian_values(objective_factor, values, e);
  if (!exact_hessian())
    return;
  integrate(w);
  for (std::size_t j = 0; j < N_; ++j) {
    const std::size_t p = interval_states(j) + m_;
    // The curvature's differenced Jacobians perturb the interval's variables: next to a region
    // where the model is not finite, they can fail where the point itself did not.
    // A solver cannot back off from a failed Hessian (Ipopt ends with Invalid_Number_Detected),
    // so that interval's block is left out instead: its Gauss-Newton approximation.
    bool curved = true;
    try {
      if (analytic_jacobians_)
        interval_curvature(j, w, multipliers);
      else
        differenced_curvature(j, w, multipliers);
    } catch (const std::exception&) {
      curved = false;
    }
    for (std::size_t r = 0; r < p; ++r) {
      for (std::size_t c = 0; c <= r; ++c)
        values[e++] = curved ? curvature_[r * p + c] : 0.0;
    }
  }
}

}  // namespace gs::detail
