#include "gainsched/optimal_control/real_time_iteration.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Core>

#include "gainsched/error.hpp"
#include "optimal_control/constraint_bounds.hpp"
#include "optimal_control/variational_system.hpp"

namespace gs {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// What ShootingTranscription checks, and what the QP does not model: exact state bounds
// (state_bounds, hard_constraints: exact). Declared limits enter as Impl::add_limits says.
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
  if (s.hard_constraints == HardConstraints::exact &&
      std::any_of(s.constraints.begin(), s.constraints.end(), [](const Constraint& c) {
        return c.kind == ConstrainedKind::state && c.hard && c.limits_level();
      })) {
    throw ConfigError(
        "the real-time iteration holds state limits with the exact L1 penalty only "
        "(hard_constraints: penalty): its stage-wise QP bounds the inputs only");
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
    add_limits();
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

  /// A penalised limit (docs/mpc.md#constraints): a side of a state limit on x_k (k = 1 .. N), or
  /// of a rate limit on the move u_k - u_{k-1} (k = 0 .. N-1). Its excess s (positive outside)
  /// costs rho_l huber_delta(s) + rho_q s^2: the exact L1 penalty with its kink rounded over
  /// [0, delta], so that the cost is piecewise quadratic and once differentiable, and
  /// every piece a quadratic of the QP's variables.
  struct Limit {
    bool move = false;  ///< a rate limit's move, else a state
    std::size_t index = 0;
    double limit = 0.0;  ///< min or max of the state, -max_rate or max_rate of the move
    double sign = 1.0;   ///< +1 for an upper limit (s = value - limit), -1 for a lower one
    double linear = 0.0;
    double quadratic = 0.0;
    double delta = 0.0;
  };

  void integrate();
  void build_dynamics();
  void build_cost_and_bounds();
  void add_limits();
  void add_penalties();
  enum class At { plan, iterate, solution };
  double excess(const Limit& limit, std::size_t k, At at) const;
  static bool applies(const Limit& limit, std::size_t k, std::size_t N) {
    return limit.move ? k < N : k > 0;
  }
  void keep_solution();
  bool zones_hold();
  bool step_to_breakpoint();
  std::size_t active_slacks() const;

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
  std::vector<Limit> limits;
  /// Per stage k = 0 .. N and limit e, [k * limits + e]: the piece of its penalty the QP's cost
  /// holds (0 inside, 1 on the rounded kink, 2 outside), from the last solution (or shifted).
  std::vector<unsigned char> zones, new_zones;
  /// The iterate z of the pieces' search: dx_k (k = 0 .. N, n + m each) and du_k (k < N).
  std::vector<double> z_states, z_inputs;
  // After shift(): x_N is re-predicted from x_{N-1} and u_{N-1} by the next integration.
  bool predict_last = false;
  RealTimeTimings timings;
  RealTimePenalties penalties;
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
  add_penalties();
  std::copy(setpoints.begin(), setpoints.end(), prepared_setpoints.begin());
  std::copy(input_lower.begin(), input_lower.end(), prepared_lower.begin());
  std::copy(input_upper.begin(), input_upper.end(), prepared_upper.begin());
}

// Input level limits tighten the input bounds (met exactly: the controller sets the input);
// every side of a state limit and of a rate limit is a penalised Limit. Outputs are left out.
void RealTimeIteration::Impl::add_limits() {
  for (const Constraint& c : settings.constraints) {
    if (c.kind == ConstrainedKind::output)
      continue;
    detail::check_constraint_index(c, n, m);
    const double rounding = 1e-6;
    if (c.kind == ConstrainedKind::input) {
      detail::tighten_input_bounds(c, m, input_lower, input_upper);
      if (c.max_rate) {
        // A rate limit is always hard: it can always be met, by keeping the input.
        const double delta = rounding * std::max(1.0, *c.max_rate);
        for (const double sign : {-1.0, 1.0}) {
          limits.push_back(
              {true, c.index, sign * *c.max_rate, sign, settings.constraint_penalty, 0.0, delta});
        }
      }
      continue;
    }
    const double linear = c.hard ? settings.constraint_penalty : settings.soft_constraint_penalty;
    const double quadratic = c.hard ? 0.0 : settings.soft_constraint_penalty;
    for (const auto& [side, sign] : {std::pair{c.min, -1.0}, std::pair{c.max, 1.0}}) {
      if (side) {
        limits.push_back({false, c.index, *side, sign, linear, quadratic,
                          rounding * std::max(1.0, std::abs(*side))});
      }
    }
  }
  zones.assign((N + 1) * limits.size(), 0);
  new_zones = zones;
  z_states.assign((N + 1) * (n + m), 0.0);
  z_inputs.assign(N * m, 0.0);
}

// How far stage k's quantity lies beyond the limit (positive outside): at the plan (the
// linearisation), at the plan plus the iterate z, or plus the QP's last solution.
double RealTimeIteration::Impl::excess(const Limit& limit, std::size_t k, At at) const {
  const std::size_t i = limit.index;
  const std::size_t width = n + m;
  double value = 0.0;
  if (!limit.move) {
    value = state_row(k)[i];
    if (at == At::iterate)
      value += z_states[k * width + i];
    else if (at == At::solution)
      value += qp.state(k)(static_cast<Eigen::Index>(i));
  } else {
    value = inputs[k * m + i] - move_row(k)[i];
    if (at == At::iterate) {
      value += z_inputs[k * m + i] - z_states[k * width + n + i];
    } else if (at == At::solution) {
      value +=
          qp.input(k)(static_cast<Eigen::Index>(i)) - qp.state(k)(static_cast<Eigen::Index>(n + i));
    }
  }
  return limit.sign * (value - limit.limit);
}

// Each limit's penalty in its zone, a quadratic 1/2 h s^2 + l s of s = a' z + sbar (z the
// stage's dx or (dv, du)): h a a' joins the Hessian and (h sbar + l) a the gradient.
void RealTimeIteration::Impl::add_penalties() {
  const std::size_t count = limits.size();
  for (std::size_t k = 0; k <= N; ++k) {
    for (std::size_t e = 0; e < count; ++e) {
      const unsigned char zone = zones[k * count + e];
      const Limit& limit = limits[e];
      if (zone == 0 || !applies(limit, k, N))
        continue;
      const double sbar = excess(limit, k, At::plan);
      const double h =
          zone == 1 ? limit.linear / limit.delta + 2.0 * limit.quadratic : 2.0 * limit.quadratic;
      const double g = limit.sign * (h * sbar + (zone == 1 ? 0.0 : limit.linear));
      const auto i = static_cast<Eigen::Index>(limit.index);
      if (!limit.move) {
        if (k == N) {
          qp.terminal_hessian()(i, i) += h;
          qp.terminal_gradient()(i) += g;
        } else {
          qp.stage(k).state_hessian(i, i) += h;
          qp.stage(k).state_gradient(i) += g;
        }
        continue;
      }
      // s = sign (du_i - dv_i) + sbar, dv_i the augmented state's u_{k-1} part.
      StagewiseQpStage& s = qp.stage(k);
      const auto v = static_cast<Eigen::Index>(n) + i;
      s.input_hessian(i, i) += h;
      s.state_hessian(v, v) += h;
      s.cross_hessian(i, v) -= h;
      s.input_gradient(i) += g;
      s.state_gradient(v) -= g;
    }
  }
}

void RealTimeIteration::Impl::keep_solution() {
  const std::size_t width = n + m;
  for (std::size_t k = 0; k <= N; ++k)
    Eigen::Map<Eigen::VectorXd>(z_states.data() + k * width, static_cast<Eigen::Index>(width)) =
        qp.state(k);
  for (std::size_t k = 0; k < N; ++k)
    Eigen::Map<Eigen::VectorXd>(z_inputs.data() + k * m, static_cast<Eigen::Index>(m)) =
        qp.input(k);
}

static unsigned char zone_of(double excess, double delta) {
  return excess <= 0.0 ? 0 : excess < delta ? 1 : 2;
}

// The pieces the iterate lies in; true when they are those the QP's cost holds (which they
// become).
bool RealTimeIteration::Impl::zones_hold() {
  const std::size_t count = limits.size();
  for (std::size_t k = 0; k <= N; ++k) {
    for (std::size_t e = 0; e < count; ++e) {
      const Limit& limit = limits[e];
      new_zones[k * count + e] =
          applies(limit, k, N) ? zone_of(excess(limit, k, At::iterate), limit.delta) : 0;
    }
  }
  if (new_zones == zones)
    return true;
  zones.swap(new_zones);
  return false;
}

// From the iterate z towards the QP's solution z* of the current pieces, as far as the first
// breakpoint of a penalty (its excess crossing 0 or delta): along the segment the cost is the
// pieces' quadratic, so the step descends. True when z* is reached (it lies in the pieces: the
// optimum, the cost being convex and once differentiable); otherwise the crossing limit changes
// its piece and z stops at the breakpoint.
bool RealTimeIteration::Impl::step_to_breakpoint() {
  const std::size_t count = limits.size();
  double first = 1.0;
  std::size_t crossing = zones.size();
  unsigned char entered = 0;
  for (std::size_t k = 0; k <= N; ++k) {
    for (std::size_t e = 0; e < count; ++e) {
      const Limit& limit = limits[e];
      if (!applies(limit, k, N))
        continue;
      const double from = excess(limit, k, At::iterate);
      const double to = excess(limit, k, At::solution);
      const unsigned char zone = zones[k * count + e];
      const auto consider = [&](double edge, unsigned char next) {
        const double t = (edge - from) / (to - from);
        if (t < first) {
          first = std::max(t, 0.0);
          crossing = k * count + e;
          entered = next;
        }
      };
      if (zone == 0 && to > 0.0)
        consider(0.0, 1);
      else if (zone == 1 && to >= limit.delta)
        consider(limit.delta, 2);
      else if (zone == 1 && to < 0.0)
        consider(0.0, 0);
      else if (zone == 2 && to < limit.delta)
        consider(limit.delta, 1);
    }
  }
  if (crossing == zones.size()) {
    keep_solution();
    return true;
  }
  const std::size_t width = n + m;
  for (std::size_t k = 0; k <= N; ++k) {
    for (std::size_t j = 0; j < width; ++j) {
      double& z = z_states[k * width + j];
      z += first * (qp.state(k)(static_cast<Eigen::Index>(j)) - z);
    }
  }
  for (std::size_t k = 0; k < N; ++k) {
    for (std::size_t i = 0; i < m; ++i) {
      double& z = z_inputs[k * m + i];
      z += first * (qp.input(k)(static_cast<Eigen::Index>(i)) - z);
    }
  }
  zones[crossing] = entered;
  return false;
}

// The limits the iterate leaves unmet by more than the rounding: active slacks.
std::size_t RealTimeIteration::Impl::active_slacks() const {
  std::size_t active = 0;
  for (std::size_t k = 0; k <= N; ++k) {
    for (const Limit& limit : limits) {
      if (applies(limit, k, N) && excess(limit, k, At::iterate) >= limit.delta)
        ++active;
    }
  }
  return active;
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
const RealTimePenalties& RealTimeIteration::penalties() const {
  return impl_->penalties;
}

void RealTimeIteration::guess_constant() {
  Impl& p = *impl_;
  for (std::size_t j = 0; j < p.N; ++j) {
    std::copy(p.u_previous.begin(), p.u_previous.end(), p.inputs.begin() + j * p.m);
    std::copy(p.x0.begin(), p.x0.end(), p.states.begin() + j * p.n);
  }
  std::copy(p.x0.begin(), p.x0.end(), p.linearisation.begin());
  p.qp.clear_active_set();
  std::fill(p.zones.begin(), p.zones.end(), 0);
  p.prepared = false;
  p.predict_last = false;
}

void RealTimeIteration::shift() {
  Impl& p = *impl_;
  std::copy_n(p.states.begin(), p.n, p.linearisation.begin());
  std::copy(p.inputs.begin() + p.m, p.inputs.end(), p.inputs.begin());
  std::copy(p.states.begin() + p.n, p.states.end(), p.states.begin());
  p.qp.shift_active_set();
  const std::size_t count = p.limits.size();
  std::copy(p.zones.begin() + static_cast<std::ptrdiff_t>(count), p.zones.end(), p.zones.begin());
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
  StagewiseQpOutcome outcome = p.qp.solve();
  result.qp_iterations = outcome.iterations;
  p.keep_solution();
  // The penalties' pieces (an active-set method on the piecewise quadratic cost): from the
  // solution of the pieces held (the last solve's, shifted), which is feasible, to the optimum,
  // a piece changed at every breakpoint met; the count bounds a degenerate cycle.
  if (!p.limits.empty()) {
    std::size_t rounds = 0;
    if (!p.zones_hold()) {
      while (true) {
        if (++rounds > 4 * p.limits.size() * (p.N + 1) + 20) {
          outcome.status = StagewiseQpStatus::iteration_limit;
          break;
        }
        p.build_cost_and_bounds();
        p.qp.prepare();
        outcome = p.qp.solve();
        result.qp_iterations += outcome.iterations;
        if (p.step_to_breakpoint())
          break;
      }
    }
    p.penalties.rounds = rounds;
    p.penalties.active_slacks = p.active_slacks();
  }
  result.qp_status = outcome.status;
  double step = 0.0;
  double input_step = 0.0;
  const std::size_t width = p.n + p.m;
  for (std::size_t k = 0; k < p.N; ++k) {
    for (std::size_t i = 0; i < p.m; ++i) {
      const double d = p.z_inputs[k * p.m + i];
      step = std::max(step, std::abs(d));
      double& u = p.inputs[k * p.m + i];
      const double range = p.input_upper[k * p.m + i] - p.input_lower[k * p.m + i];
      input_step =
          std::max(input_step,
                   std::abs(d) / (std::isfinite(range) && range > 0.0 ? range : 1.0 + std::abs(u)));
      // The QP holds a bound as a step to it, which rounding may put a hair outside.
      u = std::clamp(u + d, p.input_lower[k * p.m + i], p.input_upper[k * p.m + i]);
    }
    for (std::size_t i = 0; i < p.n; ++i) {
      const double d = p.z_states[(k + 1) * width + i];
      step = std::max(step, std::abs(d));
      p.states[k * p.n + i] += d;
    }
  }
  // The move applied meets its rate limit exactly (the penalty's rounding allows delta more).
  for (const Impl::Limit& limit : p.limits) {
    if (limit.move) {
      double& u = p.inputs[limit.index];
      const double edge = p.u_previous[limit.index] + limit.limit;
      u = limit.sign > 0.0 ? std::min(u, edge) : std::max(u, edge);
    }
  }
  std::copy(p.x0.begin(), p.x0.end(), p.linearisation.begin());
  result.step_size = step;
  result.input_step = input_step;
  p.timings.feedback = seconds_since(started);
  return result;
}

}  // namespace gs
