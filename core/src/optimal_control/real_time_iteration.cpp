#include "gainsched/optimal_control/real_time_iteration.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Core>

#include "gainsched/error.hpp"
#include "optimal_control/variational_system.hpp"

namespace gs {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// What ShootingTranscription checks, and the two things the QP does not model yet. The hook for
// the constraints work (issue 25's ShootingSettings::constraints): until the stage-wise QP has
// soft state bounds, declared state limits must be refused here as state_bounds is, input level
// limits enter as the input bounds (input_lower/input_upper) and rate limits have no place yet.
ShootingSettings checked(const Plant& model, ShootingSettings s) {
  refuse_without_derivatives(model);
  if (s.horizon == 0)
    throw ConfigError("the horizon must be at least 1 control interval");
  if (s.control_horizon != 0 && s.control_horizon != s.horizon) {
    throw ConfigError(fmt::format(
        "the real-time iteration needs the control horizon equal to the horizon ({}), got {}",
        s.horizon, s.control_horizon));
  }
  if (s.state_bounds) {
    throw ConfigError(
        "the real-time iteration does not keep predicted states within bounds (state_bounds): "
        "its stage-wise QP bounds the inputs only");
  }
  if (!(s.dt > 0.0))
    throw ConfigError(fmt::format("the control interval dt = {} is not positive", s.dt));
  const std::size_t tracked = s.controlled_states.size();
  if (s.setpoint_error.size() != tracked || s.input_change.size() != model.input_count()) {
    throw ConfigError(
        fmt::format("expected {} setpoint-error weights and {} input-change weights, got {} and {}",
                    tracked, model.input_count(), s.setpoint_error.size(), s.input_change.size()));
  }
  for (std::size_t index : s.controlled_states) {
    if (index >= model.state_count()) {
      throw ConfigError(
          fmt::format("tracked state index {} is not below {}", index, model.state_count()));
    }
  }
  s.control_horizon = s.horizon;
  return s;
}

}  // namespace

struct RealTimeIteration::Impl {
  Impl(const Plant& model, ShootingSettings s)
      : settings(checked(model, std::move(s))),
        plant(model),
        system(model),
        integrator(make_integrator(system, settings.integrator)),
        n(model.state_count()),
        m(model.input_count()),
        N(settings.horizon),
        tracked(settings.controlled_states.size()),
        qp(StagewiseQpDimensions{N, n + m, m}) {
    x0.assign(n, 0.0);
    u_previous = model.nominal_inputs();
    setpoints.assign(N * tracked, 0.0);
    const std::size_t nd = model.disturbance_count();
    disturbances.resize(N * nd);
    for (std::size_t j = 0; j < N; ++j) {
      for (std::size_t i = 0; i < nd; ++i)
        disturbances[j * nd + i] = model.disturbances()[i].nominal;
    }
    parameters = model.default_parameters();
    input_lower.resize(N * m);
    input_upper.resize(N * m);
    for (std::size_t j = 0; j < N; ++j) {
      for (std::size_t i = 0; i < m; ++i) {
        input_lower[j * m + i] = model.inputs()[i].lower;
        input_upper[j * m + i] = model.inputs()[i].upper;
      }
    }
    inputs.assign(N * m, 0.0);
    states.assign(N * n, 0.0);
    linearisation.assign(n, 0.0);
    intervals.assign(N * system.augmented_size(), 0.0);
    prepared_setpoints.assign(setpoints.size(), 0.0);
    prepared_lower.assign(input_lower.size(), 0.0);
    prepared_upper.assign(input_upper.size(), 0.0);
    prepared_previous.assign(m, 0.0);
  }

  const double* state_row(std::size_t k) const {  // xbar_k, k <= N
    return k == 0 ? linearisation.data() : states.data() + (k - 1) * n;
  }
  const double* move_row(std::size_t k) const {  // vbar_k = ubar_{k-1}, ubar_{-1} = u_{-1}
    return k == 0 ? prepared_previous.data() : inputs.data() + (k - 1) * m;
  }
  double stage_weight(std::size_t k) const {  // of x_k, k >= 1
    return k == N ? settings.terminal_weight : 1.0;
  }

  void integrate();
  void build_dynamics();
  void build_cost_and_bounds();

  ShootingSettings settings;
  const Plant& plant;
  detail::VariationalSystem system;
  std::unique_ptr<Integrator> integrator;
  std::size_t n, m, N, tracked;
  StagewiseQp qp;
  double t0 = 0.0;
  std::vector<double> x0, u_previous, setpoints, disturbances, parameters, input_lower, input_upper;
  std::vector<double> inputs, states, linearisation, intervals;
  // The data the QP's cost and bounds were built from by the last prepare().
  std::vector<double> prepared_setpoints, prepared_lower, prepared_upper, prepared_previous;
  bool prepared = false;
  // After shift(): x_N is re-predicted from x_{N-1} and u_{N-1} by the next integration.
  bool predict_last = false;
  RealTimeTimings timings;
};

void RealTimeIteration::Impl::integrate() {
  const std::size_t aug = system.augmented_size();
  const std::size_t nd = plant.disturbance_count();
  for (std::size_t k = 0; k < N; ++k) {
    const std::span<double> z(intervals.data() + k * aug, aug);
    system.start(std::span<const double>(state_row(k), n), z);
    const PlantInputs held{std::span<const double>(inputs.data() + k * m, m),
                           std::span<const double>(disturbances.data() + k * nd, nd), parameters};
    integrator->reset();
    try {
      integrator->advance(held, t0 + static_cast<double>(k) * settings.dt, settings.dt, z);
    } catch (const IntegrationError& e) {
      throw IntegrationError(
          fmt::format("real-time iteration, shooting interval {} of {}: {}", k, N, e.what()));
    }
  }
  if (predict_last) {
    std::copy_n(intervals.data() + (N - 1) * aug, n, states.data() + (N - 1) * n);
    predict_last = false;
  }
}

// The augmented state is [x; u_{k-1}]: A_k = [S_x 0; 0 0], B_k = [S_u; I], and the gap of the
// u_{k-1} part is ubar_k - vbar_{k+1} = 0 by construction.
void RealTimeIteration::Impl::build_dynamics() {
  const std::size_t aug = system.augmented_size();
  const auto rows = static_cast<Eigen::Index>(n);
  const auto cols = static_cast<Eigen::Index>(m);
  for (std::size_t k = 0; k < N; ++k) {
    StagewiseQpStage& s = qp.stage(k);
    const double* z = intervals.data() + k * aug;
    s.state_jacobian.setZero();
    s.state_jacobian.topLeftCorner(rows, rows) =
        Eigen::Map<const Eigen::MatrixXd>(z + n, rows, rows);
    s.input_jacobian.setZero();
    s.input_jacobian.topRows(rows) = Eigen::Map<const Eigen::MatrixXd>(z + n + n * n, rows, cols);
    s.input_jacobian.bottomRows(cols).setIdentity();
    s.dynamics_offset.setZero();
    const double* next = states.data() + k * n;
    for (std::size_t i = 0; i < n; ++i)
      s.dynamics_offset(static_cast<Eigen::Index>(i)) = z[i] - next[i];
  }
}

// The objective's Hessian and gradient at the plan (the factor 2 of the loop's squares: the QP
// halves its quadratic terms), and the bounds of the steps du_k.
void RealTimeIteration::Impl::build_cost_and_bounds() {
  const auto& w = settings.setpoint_error;
  const auto& q = settings.input_change;
  for (std::size_t k = 0; k < N; ++k) {
    StagewiseQpStage& s = qp.stage(k);
    s.state_hessian.setZero();
    s.cross_hessian.setZero();
    s.input_hessian.setZero();
    s.state_gradient.setZero();
    s.input_gradient.setZero();
    if (k > 0) {
      const double* x = state_row(k);
      for (std::size_t t = 0; t < tracked; ++t) {
        const std::size_t index = settings.controlled_states[t];
        const auto e = static_cast<Eigen::Index>(index);
        const double weight = stage_weight(k) * w[t];
        s.state_hessian(e, e) += 2.0 * weight;
        s.state_gradient(e) -= 2.0 * weight * (setpoints[(k - 1) * tracked + t] - x[index]);
      }
    }
    const double* u = inputs.data() + k * m;
    const double* v = move_row(k);
    for (std::size_t i = 0; i < m; ++i) {
      const auto e = static_cast<Eigen::Index>(i);
      const auto ve = static_cast<Eigen::Index>(n + i);
      s.state_hessian(ve, ve) = 2.0 * q[i];
      s.cross_hessian(e, ve) = -2.0 * q[i];
      s.input_hessian(e, e) = 2.0 * q[i];
      const double move = 2.0 * q[i] * (u[i] - v[i]);
      s.state_gradient(ve) = -move;
      s.input_gradient(e) = move;
      s.input_lower(e) = input_lower[k * m + i] - u[i];
      s.input_upper(e) = input_upper[k * m + i] - u[i];
    }
  }
  Eigen::MatrixXd& P = qp.terminal_hessian();
  Eigen::VectorXd& p = qp.terminal_gradient();
  P.setZero();
  p.setZero();
  const double* x = state_row(N);
  for (std::size_t t = 0; t < tracked; ++t) {
    const std::size_t index = settings.controlled_states[t];
    const auto e = static_cast<Eigen::Index>(index);
    const double weight = stage_weight(N) * w[t];
    P(e, e) += 2.0 * weight;
    p(e) -= 2.0 * weight * (setpoints[(N - 1) * tracked + t] - x[index]);
  }
  std::copy(setpoints.begin(), setpoints.end(), prepared_setpoints.begin());
  std::copy(input_lower.begin(), input_lower.end(), prepared_lower.begin());
  std::copy(input_upper.begin(), input_upper.end(), prepared_upper.begin());
}

RealTimeIteration::RealTimeIteration(const Plant& model, ShootingSettings settings)
    : impl_(std::make_unique<Impl>(model, std::move(settings))) {}

RealTimeIteration::~RealTimeIteration() = default;

const ShootingSettings& RealTimeIteration::settings() const {
  return impl_->settings;
}
std::size_t RealTimeIteration::horizon() const {
  return impl_->N;
}
double& RealTimeIteration::start_time() {
  return impl_->t0;
}
std::span<double> RealTimeIteration::initial_state() {
  return impl_->x0;
}
std::span<double> RealTimeIteration::previous_inputs() {
  return impl_->u_previous;
}
std::span<double> RealTimeIteration::setpoints() {
  return impl_->setpoints;
}
std::span<double> RealTimeIteration::disturbances() {
  return impl_->disturbances;
}
std::span<double> RealTimeIteration::parameters() {
  return impl_->parameters;
}
std::span<double> RealTimeIteration::input_lower() {
  return impl_->input_lower;
}
std::span<double> RealTimeIteration::input_upper() {
  return impl_->input_upper;
}
std::span<double> RealTimeIteration::inputs() {
  return impl_->inputs;
}
std::span<double> RealTimeIteration::states() {
  return impl_->states;
}
std::span<double> RealTimeIteration::linearisation_state() {
  return impl_->linearisation;
}
const RealTimeTimings& RealTimeIteration::timings() const {
  return impl_->timings;
}

void RealTimeIteration::guess_constant() {
  Impl& p = *impl_;
  for (std::size_t j = 0; j < p.N; ++j) {
    std::copy(p.u_previous.begin(), p.u_previous.end(), p.inputs.begin() + j * p.m);
    std::copy(p.x0.begin(), p.x0.end(), p.states.begin() + j * p.n);
  }
  std::copy(p.x0.begin(), p.x0.end(), p.linearisation.begin());
  p.qp.clear_active_set();
  p.prepared = false;
  p.predict_last = false;
}

void RealTimeIteration::shift() {
  Impl& p = *impl_;
  std::copy_n(p.states.begin(), p.n, p.linearisation.begin());
  std::copy(p.inputs.begin() + p.m, p.inputs.end(), p.inputs.begin());
  std::copy(p.states.begin() + p.n, p.states.end(), p.states.begin());
  p.qp.shift_active_set();
  p.prepared = false;
  p.predict_last = true;
}

void RealTimeIteration::prepare() {
  Impl& p = *impl_;
  p.prepared = false;
  const auto started = Clock::now();
  p.integrate();
  p.timings.integration = seconds_since(started);
  const auto built = Clock::now();
  std::copy(p.u_previous.begin(), p.u_previous.end(), p.prepared_previous.begin());
  p.build_dynamics();
  p.build_cost_and_bounds();
  p.qp.prepare();
  p.timings.qp_preparation = seconds_since(built);
  p.prepared = true;
}

RealTimeFeedback RealTimeIteration::feedback() {
  Impl& p = *impl_;
  if (!p.prepared)
    throw Error("RealTimeIteration::feedback() without a prepare() since the last one");
  p.prepared = false;
  const auto started = Clock::now();
  RealTimeFeedback result;
  // The linearisation holds; only the cost's linear terms and the bounds follow new data.
  if (p.setpoints != p.prepared_setpoints || p.input_lower != p.prepared_lower ||
      p.input_upper != p.prepared_upper) {
    p.build_cost_and_bounds();
    p.qp.prepare();
    result.refactorised = true;
  }
  Eigen::VectorXd& dx0 = p.qp.initial_state();
  for (std::size_t i = 0; i < p.n; ++i)
    dx0(static_cast<Eigen::Index>(i)) = p.x0[i] - p.linearisation[i];
  for (std::size_t i = 0; i < p.m; ++i)
    dx0(static_cast<Eigen::Index>(p.n + i)) = p.u_previous[i] - p.prepared_previous[i];
  const StagewiseQpOutcome outcome = p.qp.solve();
  result.qp_status = outcome.status;
  result.qp_iterations = outcome.iterations;
  double step = 0.0;
  double input_step = 0.0;
  for (std::size_t k = 0; k < p.N; ++k) {
    const Eigen::VectorXd& du = p.qp.input(k);
    for (std::size_t i = 0; i < p.m; ++i) {
      const double d = du(static_cast<Eigen::Index>(i));
      step = std::max(step, std::abs(d));
      double& u = p.inputs[k * p.m + i];
      const double range = p.input_upper[k * p.m + i] - p.input_lower[k * p.m + i];
      input_step =
          std::max(input_step,
                   std::abs(d) / (std::isfinite(range) && range > 0.0 ? range : 1.0 + std::abs(u)));
      // The QP holds a bound as a step to it, which rounding may put a hair outside.
      u = std::clamp(u + d, p.input_lower[k * p.m + i], p.input_upper[k * p.m + i]);
    }
    const Eigen::VectorXd& dx = p.qp.state(k + 1);
    for (std::size_t i = 0; i < p.n; ++i) {
      const double d = dx(static_cast<Eigen::Index>(i));
      step = std::max(step, std::abs(d));
      p.states[k * p.n + i] += d;
    }
  }
  std::copy(p.x0.begin(), p.x0.end(), p.linearisation.begin());
  result.step_size = step;
  result.input_step = input_step;
  p.timings.feedback = seconds_since(started);
  return result;
}

}  // namespace gs
