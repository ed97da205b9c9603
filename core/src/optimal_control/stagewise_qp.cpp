#include "gainsched/optimal_control/stagewise_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Cholesky>

#include "gainsched/error.hpp"

namespace gs {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// A Cholesky pivot below this fraction of its diagonal entry means the reduced Hessian is
// singular to working precision: its gains would be noise. The ratio does not change when the
// inputs are rescaled, unlike an absolute threshold.
constexpr double kSingularPivotRatio = 1e-12;
// Q, R and P_N are read as symmetric (the Cholesky factorisation reads one triangle): a larger
// asymmetry is a caller's mistake, not rounding.
constexpr double kSymmetryTolerance = 1e-9;

// The data are named the way the header's formulation names them: "stage 3: R_3 (input_hessian)".
// The text is made only for an error: a check that passes allocates nothing.
struct DataName {
  std::string_view symbol;
  std::string_view member;
};
constexpr std::size_t kTerminalStage = std::numeric_limits<std::size_t>::max();

std::string describe(std::size_t k, DataName name) {
  if (k == kTerminalStage)
    return fmt::format("stage-wise QP, terminal stage: {}_N ({})", name.symbol, name.member);
  return fmt::format("stage-wise QP, stage {}: {}_{} ({})", k, name.symbol, k, name.member);
}

void check_matrix(const Eigen::MatrixXd& matrix, std::size_t k, DataName name, Eigen::Index rows,
                  Eigen::Index cols) {
  if (matrix.rows() != rows || matrix.cols() != cols) {
    throw ConfigError(fmt::format("{} is {} x {}, expected {} x {}", describe(k, name),
                                  matrix.rows(), matrix.cols(), rows, cols));
  }
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i) {
      if (!std::isfinite(matrix(i, j))) {
        throw ConfigError(fmt::format("{} has a non-finite entry ({}) at row {}, column {}",
                                      describe(k, name), matrix(i, j), i, j));
      }
    }
  }
}

void check_symmetric(const Eigen::MatrixXd& matrix, std::size_t k, DataName name) {
  const double size = std::max(1.0, matrix.cwiseAbs().maxCoeff());
  for (Eigen::Index j = 0; j < matrix.cols(); ++j) {
    for (Eigen::Index i = j + 1; i < matrix.rows(); ++i) {
      if (std::abs(matrix(i, j) - matrix(j, i)) > kSymmetryTolerance * size) {
        throw ConfigError(fmt::format("{} is not symmetric: entry ({}, {}) is {}, ({}, {}) is {}",
                                      describe(k, name), i, j, matrix(i, j), j, i, matrix(j, i)));
      }
    }
  }
}

void check_size(const Eigen::VectorXd& vector, std::size_t k, DataName name, Eigen::Index size) {
  if (vector.size() != size) {
    throw ConfigError(
        fmt::format("{} has {} entries, expected {}", describe(k, name), vector.size(), size));
  }
}

void check_vector(const Eigen::VectorXd& vector, std::size_t k, DataName name, Eigen::Index size) {
  check_size(vector, k, name, size);
  for (Eigen::Index i = 0; i < size; ++i) {
    if (!std::isfinite(vector(i))) {
      throw ConfigError(
          fmt::format("{} has a non-finite entry ({}) at {}", describe(k, name), vector(i), i));
    }
  }
}

constexpr DataName kQ{"Q", "state_hessian"}, kS{"S", "cross_hessian"}, kR{"R", "input_hessian"},
    kq{"q", "state_gradient"}, kr{"r", "input_gradient"}, kA{"A", "state_jacobian"},
    kB{"B", "input_jacobian"}, kc{"c", "dynamics_offset"}, kLower{"lower", "input_lower"},
    kUpper{"upper", "input_upper"}, kP{"P", "terminal_hessian"}, kp{"p", "terminal_gradient"},
    kx0{"dx", "initial_state"};

void check_dimensions(const StagewiseQpDimensions& dimensions) {
  if (dimensions.horizon == 0 || dimensions.states == 0 || dimensions.inputs == 0) {
    throw ConfigError(
        fmt::format("stage-wise QP: horizon {}, {} states and {} inputs; each must be at least 1",
                    dimensions.horizon, dimensions.states, dimensions.inputs));
  }
}

}  // namespace

std::string_view status_name(StagewiseQpStatus status) {
  switch (status) {
    case StagewiseQpStatus::solved:
      return "solved";
    case StagewiseQpStatus::iteration_limit:
      return "iteration limit";
  }
  return "unknown";
}

struct StagewiseQp::Workspace {
  StagewiseQpDimensions dimensions;
  StagewiseQpSettings settings;
  std::vector<StagewiseQpStage> stages;
  Eigen::MatrixXd terminal_hessian;
  Eigen::VectorXd terminal_gradient;
  Eigen::VectorXd initial_state;
  std::vector<BoundActivity> working;  // N x m, row-major by stage

  // The Riccati feedback law for the current working set: du_k = K_k dx_k + k_k.
  std::vector<Eigen::MatrixXd> gain;
  std::vector<Eigen::VectorXd> feedforward;
  bool prepared = false;

  // The iterate, and the equality-constrained solution it steps towards.
  std::vector<Eigen::VectorXd> x, u, x_target, u_target;
  // A trial: the new feedback law rolled out with its inputs clipped, and its working set.
  std::vector<Eigen::VectorXd> x_trial, u_trial;
  std::vector<BoundActivity> working_trial;
  // At the iterate: lambda_k and the inputs' gradient of the Lagrangian without the bound
  // multipliers, g_k = R_k du_k + S_k dx_k + r_k + B_k' lambda_{k+1}; gradient_size is the
  // largest of its terms, the scale its rounding error is measured against.
  std::vector<Eigen::VectorXd> costate, gradient, lower_multiplier, upper_multiplier;
  std::vector<double> gradient_size;

  // The backward sweep's temporaries: P_{k+1}, p_{k+1} and the stage's reduced terms.
  Eigen::MatrixXd cost_hessian, pa, pb, input_input, input_state, state_state;
  Eigen::VectorXd cost_gradient, shifted_gradient, input_linear, state_linear, held, temp_n, temp_m;
  Eigen::LLT<Eigen::MatrixXd> cholesky;

  explicit Workspace(StagewiseQpSettings s) : settings(s) {}

  BoundActivity& activity(std::size_t k, std::size_t i) {
    return working[k * dimensions.inputs + i];
  }

  void resize(StagewiseQpDimensions d);
  void validate() const;
  void sanitize_working_set();
  void factorize();
  [[noreturn]] void refuse_reduced_hessian(std::size_t k);
  bool roll_out(std::vector<Eigen::VectorXd>& xs, std::vector<Eigen::VectorXd>& us, bool clip);
  void evaluate_gradient();
  double objective(const std::vector<Eigen::VectorXd>& xs, const std::vector<Eigen::VectorXd>& us);
};

void StagewiseQp::Workspace::resize(StagewiseQpDimensions d) {
  check_dimensions(d);
  dimensions = d;
  const auto N = d.horizon;
  const auto n = static_cast<Eigen::Index>(d.states);
  const auto m = static_cast<Eigen::Index>(d.inputs);
  stages.assign(N, StagewiseQpStage{});
  for (auto& stage : stages) {
    stage.state_hessian = Eigen::MatrixXd::Zero(n, n);
    stage.cross_hessian = Eigen::MatrixXd::Zero(m, n);
    stage.input_hessian = Eigen::MatrixXd::Zero(m, m);
    stage.state_gradient = Eigen::VectorXd::Zero(n);
    stage.input_gradient = Eigen::VectorXd::Zero(m);
    stage.state_jacobian = Eigen::MatrixXd::Zero(n, n);
    stage.input_jacobian = Eigen::MatrixXd::Zero(n, m);
    stage.dynamics_offset = Eigen::VectorXd::Zero(n);
    stage.input_lower = Eigen::VectorXd::Constant(m, -kInfinity);
    stage.input_upper = Eigen::VectorXd::Constant(m, kInfinity);
  }
  terminal_hessian = Eigen::MatrixXd::Zero(n, n);
  terminal_gradient = Eigen::VectorXd::Zero(n);
  initial_state = Eigen::VectorXd::Zero(n);
  working.assign(N * d.inputs, BoundActivity::free);
  gain.assign(N, Eigen::MatrixXd::Zero(m, n));
  feedforward.assign(N, Eigen::VectorXd::Zero(m));
  prepared = false;
  working_trial.assign(N * d.inputs, BoundActivity::free);
  for (auto* states : {&x, &x_target, &x_trial, &costate})
    states->assign(N + 1, Eigen::VectorXd::Zero(n));
  for (auto* inputs : {&u, &u_target, &u_trial, &gradient, &lower_multiplier, &upper_multiplier})
    inputs->assign(N, Eigen::VectorXd::Zero(m));
  gradient_size.assign(N, 0.0);
  cost_hessian = Eigen::MatrixXd::Zero(n, n);
  pa = Eigen::MatrixXd::Zero(n, n);
  pb = Eigen::MatrixXd::Zero(n, m);
  input_input = Eigen::MatrixXd::Zero(m, m);
  input_state = Eigen::MatrixXd::Zero(m, n);
  state_state = Eigen::MatrixXd::Zero(n, n);
  cost_gradient = Eigen::VectorXd::Zero(n);
  shifted_gradient = Eigen::VectorXd::Zero(n);
  input_linear = Eigen::VectorXd::Zero(m);
  state_linear = Eigen::VectorXd::Zero(n);
  held = Eigen::VectorXd::Zero(m);
  temp_n = Eigen::VectorXd::Zero(n);
  temp_m = Eigen::VectorXd::Zero(m);
  cholesky = Eigen::LLT<Eigen::MatrixXd>(m);
  // Sized once: compute() on a matrix of the same size reuses the storage.
  cholesky.compute(Eigen::MatrixXd::Identity(m, m));
}

void StagewiseQp::Workspace::validate() const {
  const auto n = static_cast<Eigen::Index>(dimensions.states);
  const auto m = static_cast<Eigen::Index>(dimensions.inputs);
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const StagewiseQpStage& stage = stages[k];
    check_matrix(stage.state_hessian, k, kQ, n, n);
    check_symmetric(stage.state_hessian, k, kQ);
    check_matrix(stage.cross_hessian, k, kS, m, n);
    check_matrix(stage.input_hessian, k, kR, m, m);
    check_symmetric(stage.input_hessian, k, kR);
    check_vector(stage.state_gradient, k, kq, n);
    check_vector(stage.input_gradient, k, kr, m);
    check_matrix(stage.state_jacobian, k, kA, n, n);
    check_matrix(stage.input_jacobian, k, kB, n, m);
    check_vector(stage.dynamics_offset, k, kc, n);
    check_size(stage.input_lower, k, kLower, m);
    check_size(stage.input_upper, k, kUpper, m);
    for (Eigen::Index i = 0; i < m; ++i) {
      const double lo = stage.input_lower(i);
      const double hi = stage.input_upper(i);
      // Written to reject NaN too; an infinite bound on the wrong side leaves nothing feasible.
      if (!(lo <= hi) || lo == kInfinity || hi == -kInfinity) {
        throw ConfigError(
            fmt::format("stage-wise QP, stage {}: input {} has no feasible value: lower_{} = {} "
                        "(input_lower), upper_{} = {} (input_upper)",
                        k, i, k, lo, k, hi));
      }
    }
  }
  check_matrix(terminal_hessian, kTerminalStage, kP, n, n);
  check_symmetric(terminal_hessian, kTerminalStage, kP);
  check_vector(terminal_gradient, kTerminalStage, kp, n);
  check_vector(initial_state, 0, kx0, n);
}

void StagewiseQp::Workspace::sanitize_working_set() {
  for (std::size_t k = 0; k < stages.size(); ++k) {
    for (std::size_t i = 0; i < dimensions.inputs; ++i) {
      const auto e = static_cast<Eigen::Index>(i);
      const double lo = stages[k].input_lower(e);
      const double hi = stages[k].input_upper(e);
      BoundActivity& a = activity(k, i);
      if (lo == hi)
        a = BoundActivity::lower;
      else if ((a == BoundActivity::lower && lo == -kInfinity) ||
               (a == BoundActivity::upper && hi == kInfinity))
        a = BoundActivity::free;
    }
  }
}

// The backward Riccati sweep with the working set's inputs held at their bounds. With
// V_{k+1}(x) = 1/2 x' P x + p' x, stage k's cost-to-go in (dx_k, du_k) has the blocks
//   H = R + B'PB, G = S + B'PA, F = Q + A'PA, h = r + B'(Pc + p), f = q + A'(Pc + p).
// A held input is a constant b_i: it moves H_{:,i} b_i into h, G_{i,:}' b_i into f, and its row
// and column of H become the identity's (with h_i = -b_i), so that one Cholesky factorisation of
// the whole m x m block solves for the free inputs and returns the held ones unchanged.
void StagewiseQp::Workspace::factorize() {
  cost_hessian = terminal_hessian;
  cost_gradient = terminal_gradient;
  const std::size_t m = dimensions.inputs;
  for (std::size_t step = stages.size(); step-- > 0;) {
    const StagewiseQpStage& s = stages[step];
    pa.noalias() = cost_hessian * s.state_jacobian;
    pb.noalias() = cost_hessian * s.input_jacobian;
    input_input = s.input_hessian;
    input_input.noalias() += s.input_jacobian.transpose() * pb;
    input_state = s.cross_hessian;
    input_state.noalias() += s.input_jacobian.transpose() * pa;
    state_state = s.state_hessian;
    state_state.noalias() += s.state_jacobian.transpose() * pa;
    shifted_gradient = cost_gradient;
    shifted_gradient.noalias() += cost_hessian * s.dynamics_offset;
    input_linear = s.input_gradient;
    input_linear.noalias() += s.input_jacobian.transpose() * shifted_gradient;
    state_linear = s.state_gradient;
    state_linear.noalias() += s.state_jacobian.transpose() * shifted_gradient;

    bool any_held = false;
    held.setZero();
    for (std::size_t i = 0; i < m; ++i) {
      const auto e = static_cast<Eigen::Index>(i);
      const BoundActivity a = activity(step, i);
      if (a != BoundActivity::free) {
        held(e) = a == BoundActivity::lower ? s.input_lower(e) : s.input_upper(e);
        any_held = true;
      }
    }
    if (any_held) {
      input_linear.noalias() += input_input * held;
      state_linear.noalias() += input_state.transpose() * held;
      for (std::size_t i = 0; i < m; ++i) {
        if (activity(step, i) == BoundActivity::free)
          continue;
        const auto e = static_cast<Eigen::Index>(i);
        input_input.row(e).setZero();
        input_input.col(e).setZero();
        input_input(e, e) = 1.0;
        input_state.row(e).setZero();
        input_linear(e) = -held(e);
      }
    }

    cholesky.compute(input_input);
    if (cholesky.info() != Eigen::Success)
      refuse_reduced_hessian(step);
    const auto& factor = cholesky.matrixLLT();
    for (Eigen::Index i = 0; i < factor.rows(); ++i) {
      if (factor(i, i) * factor(i, i) < kSingularPivotRatio * input_input(i, i))
        refuse_reduced_hessian(step);
    }
    Eigen::MatrixXd& K = gain[step];
    Eigen::VectorXd& kff = feedforward[step];
    K = input_state;
    cholesky.solveInPlace(K);
    K = -K;
    kff = input_linear;
    cholesky.solveInPlace(kff);
    kff = -kff;

    // P_k = F + G'K and p_k = f + G'k, G with the held rows zero (their terms are in f).
    cost_hessian = state_state;
    cost_hessian.noalias() += input_state.transpose() * K;
    // Rounding makes P_k drift from symmetric over a long horizon; the next H reads one triangle.
    pa = cost_hessian.transpose();
    cost_hessian += pa;
    cost_hessian *= 0.5;
    cost_gradient = state_linear;
    cost_gradient.noalias() += input_state.transpose() * kff;
  }
}

void StagewiseQp::Workspace::refuse_reduced_hessian(std::size_t k) {
  const Eigen::LLT<Eigen::MatrixXd> own(stages[k].input_hessian);
  bool input_hessian_definite = own.info() == Eigen::Success;
  for (Eigen::Index i = 0; input_hessian_definite && i < own.matrixLLT().rows(); ++i) {
    const double pivot = own.matrixLLT()(i, i);
    input_hessian_definite = pivot * pivot >= kSingularPivotRatio * stages[k].input_hessian(i, i);
  }
  if (!input_hessian_definite) {
    throw ConfigError(fmt::format(
        "stage-wise QP, stage {}: R_{} (input_hessian) is not positive definite, and neither is "
        "the reduced Hessian R_{} + B_{}' P_{} B_{} of the free inputs: the QP is not strictly "
        "convex in du_{}",
        k, k, k, k, k + 1, k, k));
  }
  throw ConfigError(fmt::format(
      "stage-wise QP, stage {}: the reduced Hessian R_{} + B_{}' P_{} B_{} of the free inputs is "
      "not positive definite (R_{} is): a stage Hessian [Q S'; S R] from stage {} on, or P_N, is "
      "indefinite",
      k, k, k, k + 1, k, k, k));
}

// Forward from dx_0 under the feedback law; with `clip`, a free input beyond a bound is set to it
// and joins the working set. Returns whether any did.
bool StagewiseQp::Workspace::roll_out(std::vector<Eigen::VectorXd>& xs,
                                      std::vector<Eigen::VectorXd>& us, bool clip) {
  bool clipped = false;
  xs[0] = initial_state;
  const std::size_t m = dimensions.inputs;
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const StagewiseQpStage& s = stages[k];
    Eigen::VectorXd& uk = us[k];
    uk.noalias() = gain[k] * xs[k];
    uk += feedforward[k];
    for (std::size_t i = 0; i < m; ++i) {
      const auto e = static_cast<Eigen::Index>(i);
      BoundActivity& a = activity(k, i);
      // Exactly at the bound, whatever the rounding of the sweep.
      if (a == BoundActivity::lower) {
        uk(e) = s.input_lower(e);
      } else if (a == BoundActivity::upper) {
        uk(e) = s.input_upper(e);
      } else if (clip && uk(e) > s.input_upper(e)) {
        uk(e) = s.input_upper(e);
        a = BoundActivity::upper;
        clipped = true;
      } else if (clip && uk(e) < s.input_lower(e)) {
        uk(e) = s.input_lower(e);
        a = BoundActivity::lower;
        clipped = true;
      }
    }
    Eigen::VectorXd& next = xs[k + 1];
    next.noalias() = s.state_jacobian * xs[k];
    next.noalias() += s.input_jacobian * uk;
    next += s.dynamics_offset;
  }
  return clipped;
}

void StagewiseQp::Workspace::evaluate_gradient() {
  const std::size_t N = stages.size();
  costate[N].noalias() = terminal_hessian * x[N];
  costate[N] += terminal_gradient;
  for (std::size_t k = N; k-- > 0;) {
    const StagewiseQpStage& s = stages[k];
    Eigen::VectorXd& g = gradient[k];
    double size = s.input_gradient.cwiseAbs().maxCoeff();
    g = s.input_gradient;
    temp_m.noalias() = s.input_hessian * u[k];
    size = std::max(size, temp_m.cwiseAbs().maxCoeff());
    g += temp_m;
    temp_m.noalias() = s.cross_hessian * x[k];
    size = std::max(size, temp_m.cwiseAbs().maxCoeff());
    g += temp_m;
    temp_m.noalias() = s.input_jacobian.transpose() * costate[k + 1];
    size = std::max(size, temp_m.cwiseAbs().maxCoeff());
    g += temp_m;
    gradient_size[k] = size;

    Eigen::VectorXd& lambda = costate[k];
    lambda = s.state_gradient;
    lambda.noalias() += s.state_hessian * x[k];
    lambda.noalias() += s.cross_hessian.transpose() * u[k];
    lambda.noalias() += s.state_jacobian.transpose() * costate[k + 1];
  }
}

double StagewiseQp::Workspace::objective(const std::vector<Eigen::VectorXd>& xs,
                                         const std::vector<Eigen::VectorXd>& us) {
  double value = 0.0;
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const StagewiseQpStage& s = stages[k];
    temp_n.noalias() = s.state_hessian * xs[k];
    temp_n *= 0.5;
    temp_n.noalias() += s.cross_hessian.transpose() * us[k];
    temp_n += s.state_gradient;
    value += xs[k].dot(temp_n);
    temp_m.noalias() = s.input_hessian * us[k];
    temp_m *= 0.5;
    temp_m += s.input_gradient;
    value += us[k].dot(temp_m);
  }
  const std::size_t N = stages.size();
  temp_n.noalias() = terminal_hessian * xs[N];
  temp_n *= 0.5;
  temp_n += terminal_gradient;
  return value + xs[N].dot(temp_n);
}

StagewiseQp::StagewiseQp(StagewiseQpDimensions dimensions, StagewiseQpSettings settings)
    : w_(std::make_unique<Workspace>(settings)) {
  w_->resize(dimensions);
}

StagewiseQp::~StagewiseQp() = default;
StagewiseQp::StagewiseQp(StagewiseQp&&) noexcept = default;
StagewiseQp& StagewiseQp::operator=(StagewiseQp&&) noexcept = default;

void StagewiseQp::resize(StagewiseQpDimensions dimensions) {
  w_->resize(dimensions);
}

const StagewiseQpDimensions& StagewiseQp::dimensions() const {
  return w_->dimensions;
}

StagewiseQpSettings& StagewiseQp::settings() {
  return w_->settings;
}

StagewiseQpStage& StagewiseQp::stage(std::size_t k) {
  return w_->stages.at(k);
}

const StagewiseQpStage& StagewiseQp::stage(std::size_t k) const {
  return w_->stages.at(k);
}

Eigen::MatrixXd& StagewiseQp::terminal_hessian() {
  return w_->terminal_hessian;
}

Eigen::VectorXd& StagewiseQp::terminal_gradient() {
  return w_->terminal_gradient;
}

Eigen::VectorXd& StagewiseQp::initial_state() {
  return w_->initial_state;
}

void StagewiseQp::prepare() {
  w_->prepared = false;
  w_->validate();
  w_->sanitize_working_set();
  w_->factorize();
  w_->prepared = true;
}

StagewiseQpOutcome StagewiseQp::solve() {
  Workspace& w = *w_;
  if (w.prepared) {
    // prepare() checked everything but the initial state, which may have changed since.
    check_vector(w.initial_state, 0, kx0, static_cast<Eigen::Index>(w.dimensions.states));
  } else {
    prepare();
  }
  w.prepared = false;
  const std::size_t N = w.dimensions.horizon;
  const std::size_t m = w.dimensions.inputs;
  const std::size_t max_iterations =
      w.settings.max_iterations > 0 ? w.settings.max_iterations : 2 * N * m + 20;
  StagewiseQpOutcome outcome;
  outcome.status = StagewiseQpStatus::iteration_limit;
  outcome.iterations = 1;
  // The clipped rollout is feasible; without a clip it is the working set's own solution.
  bool at_target = !w.roll_out(w.x, w.u, true);
  while (true) {
    if (at_target) {
      w.evaluate_gradient();
      // Every held input whose multiplier is negative beyond rounding leaves at once: the step
      // towards the new target still decreases the objective (it is convex and the target is its
      // minimum over a space that holds the iterate), and a released input that would move out
      // is caught by the ratio test and held again.
      const auto must_release = [&](std::size_t k, std::size_t i) {
        const auto e = static_cast<Eigen::Index>(i);
        const BoundActivity a = w.activity(k, i);
        if (a == BoundActivity::free || w.stages[k].input_lower(e) == w.stages[k].input_upper(e))
          return false;
        const double multiplier = a == BoundActivity::lower ? w.gradient[k](e) : -w.gradient[k](e);
        return multiplier < -w.settings.dual_tolerance * (1.0 + w.gradient_size[k]);
      };
      bool optimal = true;
      for (std::size_t k = 0; k < N && optimal; ++k) {
        for (std::size_t i = 0; i < m && optimal; ++i)
          optimal = !must_release(k, i);
      }
      if (optimal) {
        outcome.status = StagewiseQpStatus::solved;
        break;
      }
      if (outcome.iterations >= max_iterations)
        break;
      for (std::size_t k = 0; k < N; ++k) {
        for (std::size_t i = 0; i < m; ++i) {
          if (must_release(k, i))
            w.activity(k, i) = BoundActivity::free;
        }
      }
    } else if (outcome.iterations >= max_iterations) {
      break;
    }

    w.factorize();
    ++outcome.iterations;
    w.roll_out(w.x_target, w.u_target, false);
    // The longest step towards the target that keeps the free inputs within their bounds.
    double step = 1.0;
    std::size_t block_stage = N;
    std::size_t block_input = 0;
    BoundActivity block_side = BoundActivity::free;
    for (std::size_t k = 0; k < N; ++k) {
      const StagewiseQpStage& s = w.stages[k];
      for (std::size_t i = 0; i < m; ++i) {
        if (w.activity(k, i) != BoundActivity::free)
          continue;
        const auto e = static_cast<Eigen::Index>(i);
        const double from = w.u[k](e);
        const double move = w.u_target[k](e) - from;
        double reach = kInfinity;
        BoundActivity side = BoundActivity::free;
        if (move > 0.0 && s.input_upper(e) < kInfinity) {
          reach = (s.input_upper(e) - from) / move;
          side = BoundActivity::upper;
        } else if (move < 0.0 && s.input_lower(e) > -kInfinity) {
          reach = (s.input_lower(e) - from) / move;
          side = BoundActivity::lower;
        }
        if (reach < step) {
          step = std::max(reach, 0.0);
          block_stage = k;
          block_input = i;
          block_side = side;
        }
      }
    }
    if (block_stage == N) {
      std::swap(w.x, w.x_target);
      std::swap(w.u, w.u_target);
      at_target = true;
      continue;
    }
    for (std::size_t k = 0; k <= N; ++k)
      w.x[k] += step * (w.x_target[k] - w.x[k]);
    for (std::size_t k = 0; k < N; ++k)
      w.u[k] += step * (w.u_target[k] - w.u[k]);
    const auto e = static_cast<Eigen::Index>(block_input);
    const StagewiseQpStage& blocking = w.stages[block_stage];
    w.u[block_stage](e) =
        block_side == BoundActivity::lower ? blocking.input_lower(e) : blocking.input_upper(e);
    at_target = false;
    // The blocked step adds one bound; the clipped feedback law may add many at once. Taken
    // only where its objective is lower, so the objective still never increases.
    std::copy(w.working.begin(), w.working.end(), w.working_trial.begin());
    w.working.swap(w.working_trial);
    w.roll_out(w.x_trial, w.u_trial, true);
    if (w.objective(w.x_trial, w.u_trial) < w.objective(w.x, w.u)) {
      std::swap(w.x, w.x_trial);
      std::swap(w.u, w.u_trial);
      continue;
    }
    w.working.swap(w.working_trial);
    w.activity(block_stage, block_input) = block_side;
  }
  if (!at_target)
    w.evaluate_gradient();

  // At the solution g_k = mu_lower - mu_upper; the clamp drops rounding of the wrong sign.
  for (std::size_t k = 0; k < N; ++k) {
    const StagewiseQpStage& s = w.stages[k];
    for (std::size_t i = 0; i < m; ++i) {
      const auto e = static_cast<Eigen::Index>(i);
      const BoundActivity a = w.activity(k, i);
      const bool fixed = s.input_lower(e) == s.input_upper(e);
      const double g = w.gradient[k](e);
      w.lower_multiplier[k](e) =
          a == BoundActivity::lower || (fixed && a != BoundActivity::free) ? std::max(g, 0.0) : 0.0;
      w.upper_multiplier[k](e) = a == BoundActivity::upper || (fixed && a != BoundActivity::free)
                                     ? std::max(-g, 0.0)
                                     : 0.0;
      if (a != BoundActivity::free)
        ++outcome.active_bounds;
    }
  }
  outcome.objective = w.objective(w.x, w.u);
  return outcome;
}

const Eigen::VectorXd& StagewiseQp::state(std::size_t k) const {
  return w_->x.at(k);
}

const Eigen::VectorXd& StagewiseQp::input(std::size_t k) const {
  return w_->u.at(k);
}

const Eigen::VectorXd& StagewiseQp::costate(std::size_t k) const {
  return w_->costate.at(k);
}

const Eigen::VectorXd& StagewiseQp::input_lower_multiplier(std::size_t k) const {
  return w_->lower_multiplier.at(k);
}

const Eigen::VectorXd& StagewiseQp::input_upper_multiplier(std::size_t k) const {
  return w_->upper_multiplier.at(k);
}

std::span<BoundActivity> StagewiseQp::active_set() {
  return w_->working;
}

void StagewiseQp::clear_active_set() {
  std::fill(w_->working.begin(), w_->working.end(), BoundActivity::free);
}

void StagewiseQp::shift_active_set() {
  const std::size_t m = w_->dimensions.inputs;
  auto& working = w_->working;
  std::copy(working.begin() + static_cast<std::ptrdiff_t>(m), working.end(), working.begin());
}

}  // namespace gs
