// The stage-wise QP solver (core/include/gainsched/optimal_control/stagewise_qp.hpp) against
// references written here with dense Eigen algebra: the KKT system of the whole QP, the LQR gain
// of the discrete algebraic Riccati equation, and every active set of a tiny bounded problem.
#include "gainsched/optimal_control/stagewise_qp.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Dense>

#include "gainsched/error.hpp"

// Allocation counting: the executable's malloc takes precedence over libc's for the library too,
// so the solver's (and Eigen's, and operator new's) allocations pass through it. The sanitizers
// replace malloc themselves; there the test is skipped.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define GAINSCHED_COUNTS_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define GAINSCHED_COUNTS_ALLOCATIONS 0
#endif
#endif
#ifndef GAINSCHED_COUNTS_ALLOCATIONS
#define GAINSCHED_COUNTS_ALLOCATIONS 1
#endif

#if GAINSCHED_COUNTS_ALLOCATIONS
namespace {
std::atomic<bool> counting_allocations{false};
std::atomic<long> allocations{0};
void count_allocation() {
  if (counting_allocations.load(std::memory_order_relaxed))
    allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

// glibc's own entry points, which its malloc, calloc and realloc are.
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_calloc(std::size_t count, std::size_t size);
extern "C" void* __libc_realloc(void* pointer, std::size_t size);

extern "C" void* malloc(std::size_t size) noexcept {
  count_allocation();
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t count, std::size_t size) noexcept {
  count_allocation();
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* pointer, std::size_t size) noexcept {
  count_allocation();
  return __libc_realloc(pointer, size);
}
#endif

namespace gs {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using ::testing::HasSubstr;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct Problem {
  std::size_t N = 0, n = 0, m = 0;
  std::vector<StagewiseQpStage> stages;
  MatrixXd terminal_hessian;
  VectorXd terminal_gradient;
  VectorXd initial_state;
};

MatrixXd uniform(std::mt19937& random, Eigen::Index rows, Eigen::Index cols, double scale) {
  std::uniform_real_distribution<double> value(-scale, scale);
  MatrixXd result(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i)
      result(i, j) = value(random);
  }
  return result;
}

// Well conditioned: every stage Hessian [Q S'; S R] has its eigenvalues in [0.5, a few], the
// dynamics are near the identity, so the dense KKT system is accurate to near rounding.
Problem random_problem(unsigned seed, std::size_t N, std::size_t n, std::size_t m) {
  std::mt19937 random(seed);
  Problem problem{N, n, m, {}, {}, {}, {}};
  const auto ni = static_cast<Eigen::Index>(n);
  const auto mi = static_cast<Eigen::Index>(m);
  for (std::size_t k = 0; k < N; ++k) {
    const MatrixXd root = uniform(random, ni + mi, ni + mi, 1.0);
    const MatrixXd hessian = root * root.transpose() / static_cast<double>(n + m) +
                             0.5 * MatrixXd::Identity(ni + mi, ni + mi);
    StagewiseQpStage stage;
    stage.state_hessian = hessian.topLeftCorner(ni, ni);
    stage.cross_hessian = hessian.bottomLeftCorner(mi, ni);
    stage.input_hessian = hessian.bottomRightCorner(mi, mi);
    stage.state_gradient = uniform(random, ni, 1, 1.0);
    stage.input_gradient = uniform(random, mi, 1, 1.0);
    stage.state_jacobian = MatrixXd::Identity(ni, ni) + uniform(random, ni, ni, 0.3);
    stage.input_jacobian = uniform(random, ni, mi, 1.0);
    stage.dynamics_offset = uniform(random, ni, 1, 0.1);
    stage.input_lower = VectorXd::Constant(mi, -kInfinity);
    stage.input_upper = VectorXd::Constant(mi, kInfinity);
    problem.stages.push_back(stage);
  }
  const MatrixXd root = uniform(random, ni, ni, 1.0);
  problem.terminal_hessian = root * root.transpose() + MatrixXd::Identity(ni, ni);
  problem.terminal_gradient = uniform(random, ni, 1, 1.0);
  problem.initial_state = uniform(random, ni, 1, 2.0);
  return problem;
}

void set_input_bounds(Problem& problem, double lower, double upper) {
  for (auto& stage : problem.stages) {
    stage.input_lower.setConstant(lower);
    stage.input_upper.setConstant(upper);
  }
}

StagewiseQp make_solver(const Problem& problem) {
  StagewiseQp qp({problem.N, problem.n, problem.m});
  for (std::size_t k = 0; k < problem.N; ++k)
    qp.stage(k) = problem.stages[k];
  qp.terminal_hessian() = problem.terminal_hessian;
  qp.terminal_gradient() = problem.terminal_gradient;
  qp.initial_state() = problem.initial_state;
  return qp;
}

// The whole QP as one equality-constrained problem in z = (du_0 .. du_{N-1}, dx_1 .. dx_N):
// minimise 1/2 z'Hz + g'z + constant subject to C z = d, some inputs held at given values.
struct DenseQp {
  MatrixXd hessian;
  VectorXd gradient;
  double constant = 0.0;
  MatrixXd dynamics;  // the rows x_{k+1} - A_k x_k - B_k u_k = c_k (+ A_0 x_0 for k = 0)
  VectorXd dynamics_rhs;
};

Eigen::Index input_at(const Problem& p, std::size_t k) {
  return static_cast<Eigen::Index>(k * p.m);
}
Eigen::Index state_at(const Problem& p, std::size_t k) {  // k >= 1
  return static_cast<Eigen::Index>(p.N * p.m + (k - 1) * p.n);
}

DenseQp dense(const Problem& p) {
  const auto n = static_cast<Eigen::Index>(p.n);
  const auto m = static_cast<Eigen::Index>(p.m);
  const auto size = static_cast<Eigen::Index>(p.N * (p.n + p.m));
  DenseQp qp;
  qp.hessian = MatrixXd::Zero(size, size);
  qp.gradient = VectorXd::Zero(size);
  qp.dynamics = MatrixXd::Zero(static_cast<Eigen::Index>(p.N * p.n), size);
  qp.dynamics_rhs = VectorXd::Zero(static_cast<Eigen::Index>(p.N * p.n));
  const VectorXd& x0 = p.initial_state;
  for (std::size_t k = 0; k < p.N; ++k) {
    const StagewiseQpStage& s = p.stages[k];
    const Eigen::Index u = input_at(p, k);
    qp.hessian.block(u, u, m, m) += s.input_hessian;
    qp.gradient.segment(u, m) += s.input_gradient;
    if (k == 0) {
      qp.gradient.segment(u, m) += s.cross_hessian * x0;
      qp.constant += 0.5 * x0.dot(s.state_hessian * x0) + s.state_gradient.dot(x0);
    } else {
      const Eigen::Index x = state_at(p, k);
      qp.hessian.block(x, x, n, n) += s.state_hessian;
      qp.hessian.block(u, x, m, n) += s.cross_hessian;
      qp.hessian.block(x, u, n, m) += s.cross_hessian.transpose();
      qp.gradient.segment(x, n) += s.state_gradient;
    }
    const auto row = static_cast<Eigen::Index>(k * p.n);
    qp.dynamics.block(row, state_at(p, k + 1), n, n) = MatrixXd::Identity(n, n);
    qp.dynamics.block(row, u, n, m) = -s.input_jacobian;
    qp.dynamics_rhs.segment(row, n) = s.dynamics_offset;
    if (k == 0)
      qp.dynamics_rhs.segment(row, n) += s.state_jacobian * x0;
    else
      qp.dynamics.block(row, state_at(p, k), n, n) = -s.state_jacobian;
  }
  const Eigen::Index last = state_at(p, p.N);
  qp.hessian.block(last, last, n, n) += p.terminal_hessian;
  qp.gradient.segment(last, n) += p.terminal_gradient;
  return qp;
}

struct Held {
  Eigen::Index index;  // into z
  double value;
};

struct DenseSolution {
  VectorXd z;
  VectorXd dynamics_multiplier;  // nu, = -lambda_{k+1} for row block k
  VectorXd held_multiplier;      // eta: grad f + C' nu + eta = 0 on the held inputs
  double objective = 0.0;
};

DenseSolution solve_dense(const DenseQp& qp, const std::vector<Held>& held) {
  const Eigen::Index size = qp.hessian.rows();
  const Eigen::Index rows = qp.dynamics.rows();
  const auto fixed = static_cast<Eigen::Index>(held.size());
  const Eigen::Index total = size + rows + fixed;
  MatrixXd kkt = MatrixXd::Zero(total, total);
  VectorXd rhs = VectorXd::Zero(total);
  kkt.topLeftCorner(size, size) = qp.hessian;
  kkt.block(0, size, size, rows) = qp.dynamics.transpose();
  kkt.block(size, 0, rows, size) = qp.dynamics;
  rhs.head(size) = -qp.gradient;
  rhs.segment(size, rows) = qp.dynamics_rhs;
  for (Eigen::Index j = 0; j < fixed; ++j) {
    kkt(held[static_cast<std::size_t>(j)].index, size + rows + j) = 1.0;
    kkt(size + rows + j, held[static_cast<std::size_t>(j)].index) = 1.0;
    rhs(size + rows + j) = held[static_cast<std::size_t>(j)].value;
  }
  const VectorXd solution = kkt.fullPivLu().solve(rhs);
  DenseSolution result;
  result.z = solution.head(size);
  result.dynamics_multiplier = solution.segment(size, rows);
  result.held_multiplier = solution.tail(fixed);
  result.objective =
      0.5 * result.z.dot(qp.hessian * result.z) + qp.gradient.dot(result.z) + qp.constant;
  return result;
}

// The solver's trajectory in the dense layout.
VectorXd solver_z(const StagewiseQp& qp, const Problem& p) {
  VectorXd z(static_cast<Eigen::Index>(p.N * (p.n + p.m)));
  for (std::size_t k = 0; k < p.N; ++k) {
    z.segment(input_at(p, k), static_cast<Eigen::Index>(p.m)) = qp.input(k);
    z.segment(state_at(p, k + 1), static_cast<Eigen::Index>(p.n)) = qp.state(k + 1);
  }
  return z;
}

double relative_difference(const VectorXd& a, const VectorXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

TEST(StagewiseQpTest, UnconstrainedEqualsTheDenseKktSolution) {
  for (const auto& [N, n, m] :
       {std::tuple{1u, 1u, 1u}, {6u, 3u, 2u}, {20u, 4u, 2u}, {8u, 2u, 3u}}) {
    SCOPED_TRACE(testing::Message() << "N = " << N << ", n = " << n << ", m = " << m);
    const Problem problem = random_problem(7 + N, N, n, m);
    StagewiseQp qp = make_solver(problem);
    const StagewiseQpOutcome outcome = qp.solve();
    EXPECT_EQ(outcome.status, StagewiseQpStatus::solved);
    EXPECT_EQ(outcome.iterations, 1u);
    EXPECT_EQ(outcome.active_bounds, 0u);

    const DenseQp reference = dense(problem);
    const DenseSolution exact = solve_dense(reference, {});
    EXPECT_LT(relative_difference(solver_z(qp, problem), exact.z), 1e-10);
    EXPECT_EQ(qp.state(0), problem.initial_state);
    EXPECT_NEAR(outcome.objective, exact.objective,
                1e-10 * std::max(1.0, std::abs(exact.objective)));
    VectorXd lambda(static_cast<Eigen::Index>(N * n));
    for (std::size_t k = 0; k < N; ++k)
      lambda.segment(static_cast<Eigen::Index>(k * n), static_cast<Eigen::Index>(n)) =
          -qp.costate(k + 1);
    EXPECT_LT(relative_difference(lambda, exact.dynamics_multiplier), 1e-9);
  }
}

// The DARE's solution by iterating the Riccati equation from Q until it stops changing.
MatrixXd dare(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R) {
  MatrixXd P = Q;
  for (int iteration = 0; iteration < 100000; ++iteration) {
    const MatrixXd gain = (R + B.transpose() * P * B).ldlt().solve(B.transpose() * P * A);
    MatrixXd next = Q + A.transpose() * P * A - A.transpose() * P * B * gain;
    next = 0.5 * (next + next.transpose()).eval();
    const double change = (next - P).norm();
    P = next;
    if (change <= 1e-15 * P.norm())
      return P;
  }
  ADD_FAILURE() << "the Riccati iteration did not converge";
  return P;
}

TEST(StagewiseQpTest, TerminalDareSolutionGivesTheLqrGainAtEveryStage) {
  std::mt19937 random(3);
  const std::size_t n = 3;
  const std::size_t m = 2;
  // Open-loop unstable (a spectral radius above 1), so the gain is not small.
  MatrixXd A(3, 3);
  A << 1.1, 0.2, 0.0, 0.0, 0.9, 0.3, 0.1, 0.0, 1.05;
  const MatrixXd B = uniform(random, 3, 2, 1.0);
  const MatrixXd Q = MatrixXd::Identity(3, 3);
  MatrixXd R(2, 2);
  R << 0.5, 0.1, 0.1, 2.0;
  const MatrixXd P = dare(A, B, Q, R);
  const MatrixXd K = (R + B.transpose() * P * B).ldlt().solve(B.transpose() * P * A);

  const std::size_t N = 10;
  StagewiseQp qp({N, n, m});
  for (std::size_t k = 0; k < N; ++k) {
    qp.stage(k).state_hessian = Q;
    qp.stage(k).input_hessian = R;
    qp.stage(k).state_jacobian = A;
    qp.stage(k).input_jacobian = B;
  }
  qp.terminal_hessian() = P;
  qp.initial_state() << 1.0, -2.0, 0.5;
  ASSERT_EQ(qp.solve().status, StagewiseQpStatus::solved);
  const VectorXd first = -K * qp.initial_state();
  EXPECT_LT(relative_difference(qp.input(0), first), 1e-10) << qp.input(0).transpose();
  for (std::size_t k = 1; k < N; ++k) {
    const VectorXd lqr = -K * qp.state(k);
    EXPECT_LT(relative_difference(qp.input(k), lqr), 1e-10) << "stage " << k;
  }
}

// The solver's KKT conditions, checked on the dense form with the solver's own multipliers:
// stationarity, feasibility, the multipliers' signs and complementarity.
void expect_kkt(const StagewiseQp& qp, const Problem& p, double tolerance) {
  const DenseQp reference = dense(p);
  const VectorXd z = solver_z(qp, p);
  VectorXd nu(static_cast<Eigen::Index>(p.N * p.n));
  VectorXd bounds = VectorXd::Zero(z.size());  // -mu_lower + mu_upper on the inputs
  for (std::size_t k = 0; k < p.N; ++k) {
    nu.segment(static_cast<Eigen::Index>(k * p.n), static_cast<Eigen::Index>(p.n)) =
        -qp.costate(k + 1);
    const auto m = static_cast<Eigen::Index>(p.m);
    bounds.segment(input_at(p, k), m) = qp.input_upper_multiplier(k) - qp.input_lower_multiplier(k);
    for (Eigen::Index i = 0; i < m; ++i) {
      const double u = qp.input(k)(i);
      const double lo = p.stages[k].input_lower(i);
      const double hi = p.stages[k].input_upper(i);
      EXPECT_GE(u, lo) << "stage " << k << ", input " << i;
      EXPECT_LE(u, hi) << "stage " << k << ", input " << i;
      EXPECT_GE(qp.input_lower_multiplier(k)(i), 0.0);
      EXPECT_GE(qp.input_upper_multiplier(k)(i), 0.0);
      if (qp.input_lower_multiplier(k)(i) > 0.0) {
        EXPECT_EQ(u, lo) << "a lower multiplier off the bound, stage " << k << ", input " << i;
      }
      if (qp.input_upper_multiplier(k)(i) > 0.0) {
        EXPECT_EQ(u, hi) << "an upper multiplier off the bound, stage " << k << ", input " << i;
      }
    }
  }
  const VectorXd stationarity =
      reference.hessian * z + reference.gradient + reference.dynamics.transpose() * nu + bounds;
  EXPECT_LT(stationarity.cwiseAbs().maxCoeff(), tolerance) << stationarity.transpose();
  const VectorXd feasibility = reference.dynamics * z - reference.dynamics_rhs;
  EXPECT_LT(feasibility.cwiseAbs().maxCoeff(), tolerance);
}

TEST(StagewiseQpTest, ActiveInputBoundsEqualTheBestOfEveryActiveSet) {
  // N = 3, m = 1: each input free, at its lower or at its upper bound, 27 active sets. The
  // optimum is the feasible one of least objective.
  for (const unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    Problem problem = random_problem(seed, 3, 2, 1);
    problem.initial_state *= 2.0;
    set_input_bounds(problem, -0.4, 0.3);
    const DenseQp reference = dense(problem);
    ASSERT_GT(solve_dense(reference, {}).z.head(3).cwiseAbs().maxCoeff(), 0.4)
        << "the unconstrained solution keeps the bounds: the case tests nothing";

    DenseSolution best;
    std::vector<Held> best_held;
    double best_objective = kInfinity;
    for (int code = 0; code < 27; ++code) {
      std::vector<Held> held;
      for (std::size_t k = 0, rest = static_cast<std::size_t>(code); k < 3; ++k, rest /= 3) {
        if (rest % 3 == 1)
          held.push_back({static_cast<Eigen::Index>(k), -0.4});
        else if (rest % 3 == 2)
          held.push_back({static_cast<Eigen::Index>(k), 0.3});
      }
      const DenseSolution candidate = solve_dense(reference, held);
      const bool feasible = (candidate.z.head(3).array() >= -0.4 - 1e-12).all() &&
                            (candidate.z.head(3).array() <= 0.3 + 1e-12).all();
      if (feasible && candidate.objective < best_objective) {
        best_objective = candidate.objective;
        best = candidate;
        best_held = held;
      }
    }
    ASSERT_FALSE(best_held.empty());

    StagewiseQp qp = make_solver(problem);
    const StagewiseQpOutcome outcome = qp.solve();
    ASSERT_EQ(outcome.status, StagewiseQpStatus::solved);
    EXPECT_EQ(outcome.active_bounds, best_held.size());
    EXPECT_LT(relative_difference(solver_z(qp, problem), best.z), 1e-10);
    EXPECT_NEAR(outcome.objective, best_objective, 1e-10 * std::max(1.0, std::abs(best_objective)));
    // The reference's multipliers of the held inputs: eta = -mu_lower at the lower bound,
    // +mu_upper at the upper.
    for (std::size_t j = 0; j < best_held.size(); ++j) {
      const auto k = static_cast<std::size_t>(best_held[j].index);
      const double eta = best.held_multiplier(static_cast<Eigen::Index>(j));
      const double solver = best_held[j].value < 0.0 ? -qp.input_lower_multiplier(k)(0)
                                                     : qp.input_upper_multiplier(k)(0);
      EXPECT_NEAR(solver, eta, 1e-9) << "stage " << k;
      EXPECT_GT(std::abs(eta), 0.0);
    }
    expect_kkt(qp, problem, 1e-10);
  }
}

Problem bounded_problem() {
  Problem problem = random_problem(11, 20, 4, 2);
  problem.initial_state *= 3.0;
  set_input_bounds(problem, -0.5, 0.5);
  // Stage 4's first input has no upper bound, stage 5's second is fixed.
  problem.stages[4].input_upper(0) = kInfinity;
  problem.stages[5].input_lower(1) = 0.2;
  problem.stages[5].input_upper(1) = 0.2;
  return problem;
}

TEST(StagewiseQpTest, ManyActiveBoundsSatisfyTheKktConditions) {
  const Problem problem = bounded_problem();
  StagewiseQp qp = make_solver(problem);
  const StagewiseQpOutcome outcome = qp.solve();
  ASSERT_EQ(outcome.status, StagewiseQpStatus::solved);
  EXPECT_GE(outcome.active_bounds, 5u);
  EXPECT_EQ(qp.input(5)(1), 0.2);
  expect_kkt(qp, problem, 1e-9);
}

TEST(StagewiseQpTest, WarmStartTakesNoMoreIterations) {
  const Problem problem = bounded_problem();
  StagewiseQp qp = make_solver(problem);
  const StagewiseQpOutcome cold = qp.solve();
  ASSERT_EQ(cold.status, StagewiseQpStatus::solved);
  ASSERT_GT(cold.iterations, 1u) << "the cold start found the active set at once: no test";
  const VectorXd first = solver_z(qp, problem);

  const StagewiseQpOutcome warm = qp.solve();
  ASSERT_EQ(warm.status, StagewiseQpStatus::solved);
  EXPECT_LE(warm.iterations, cold.iterations);
  EXPECT_EQ(warm.iterations, 1u);
  EXPECT_LT(relative_difference(solver_z(qp, problem), first), 1e-12);

  // The real-time split: prepare() factorises for the working set, solve() reuses it.
  qp.prepare();
  const StagewiseQpOutcome prepared = qp.solve();
  EXPECT_EQ(prepared.iterations, 1u);
  EXPECT_LT(relative_difference(solver_z(qp, problem), first), 1e-12);

  qp.clear_active_set();
  EXPECT_EQ(qp.solve().iterations, cold.iterations);
}

TEST(StagewiseQpTest, SolveAfterPrepareUsesTheNewInitialState) {
  // The real-time split: factorised for the last active set, then dx_0 moves (a little, so the
  // active set stays, and a lot, so it changes).
  for (const double move : {0.01, 1.0}) {
    SCOPED_TRACE(testing::Message() << "dx_0 moved by " << move);
    Problem problem = bounded_problem();
    StagewiseQp qp = make_solver(problem);
    ASSERT_EQ(qp.solve().status, StagewiseQpStatus::solved);
    qp.prepare();
    problem.initial_state.array() += move;
    qp.initial_state() = problem.initial_state;
    const StagewiseQpOutcome outcome = qp.solve();
    ASSERT_EQ(outcome.status, StagewiseQpStatus::solved);
    StagewiseQp fresh = make_solver(problem);
    ASSERT_EQ(fresh.solve().status, StagewiseQpStatus::solved);
    EXPECT_LT(relative_difference(solver_z(qp, problem), solver_z(fresh, problem)), 1e-10);
    expect_kkt(qp, problem, 1e-9);
  }
}

TEST(StagewiseQpTest, ShiftMovesTheWorkingSetOneStageForward) {
  StagewiseQp qp({3, 1, 2});
  const auto set = qp.active_set();
  ASSERT_EQ(set.size(), 6u);
  const BoundActivity rows[] = {BoundActivity::lower, BoundActivity::free, BoundActivity::upper,
                                BoundActivity::lower, BoundActivity::free, BoundActivity::upper};
  std::copy(std::begin(rows), std::end(rows), set.begin());
  qp.shift_active_set();
  const BoundActivity shifted[] = {BoundActivity::upper, BoundActivity::lower,
                                   BoundActivity::free,  BoundActivity::upper,
                                   BoundActivity::free,  BoundActivity::upper};
  EXPECT_TRUE(std::equal(set.begin(), set.end(), std::begin(shifted)));
  qp.clear_active_set();
  EXPECT_TRUE(std::all_of(set.begin(), set.end(),
                          [](BoundActivity a) { return a == BoundActivity::free; }));
}

TEST(StagewiseQpTest, IterationLimitStopsAtAFeasiblePoint) {
  const Problem problem = bounded_problem();
  StagewiseQp optimal = make_solver(problem);
  const double best = optimal.solve().objective;

  StagewiseQp qp = make_solver(problem);
  qp.settings().max_iterations = 2;
  const StagewiseQpOutcome outcome = qp.solve();
  EXPECT_EQ(outcome.status, StagewiseQpStatus::iteration_limit);
  EXPECT_EQ(status_name(outcome.status), "iteration limit");
  EXPECT_EQ(outcome.iterations, 2u);
  EXPECT_GT(outcome.objective, best);
  for (std::size_t k = 0; k < problem.N; ++k) {
    EXPECT_TRUE((qp.input(k).array() >= problem.stages[k].input_lower.array()).all());
    EXPECT_TRUE((qp.input(k).array() <= problem.stages[k].input_upper.array()).all());
  }
}

std::string error_of(StagewiseQp& qp) {
  try {
    qp.solve();
  } catch (const ConfigError& error) {
    return error.what();
  }
  return "no error";
}

TEST(StagewiseQpTest, BadDataNamesTheStageAndTheMatrix) {
  const Problem problem = random_problem(5, 6, 3, 2);
  {
    StagewiseQp qp = make_solver(problem);
    qp.stage(2).input_hessian = -MatrixXd::Identity(2, 2);
    EXPECT_THAT(error_of(qp), HasSubstr("stage 2: R_2 (input_hessian) is not positive definite"));
  }
  {
    // R_4 alone is fine; B_4' P_5 B_4 cannot save a negative curvature this large.
    StagewiseQp qp = make_solver(problem);
    qp.stage(4).state_hessian = -100.0 * MatrixXd::Identity(3, 3);
    qp.stage(4).cross_hessian.setZero();
    qp.stage(3).input_jacobian *= 10.0;
    EXPECT_THAT(error_of(qp),
                HasSubstr("stage 3: the reduced Hessian R_3 + B_3' P_4 B_3 of the free inputs is "
                          "not positive definite (R_3 is)"));
  }
  {
    StagewiseQp qp = make_solver(problem);
    qp.stage(1).input_jacobian = MatrixXd::Zero(3, 3);
    EXPECT_THAT(error_of(qp), HasSubstr("stage 1: B_1 (input_jacobian) is 3 x 3, expected 3 x 2"));
  }
  {
    StagewiseQp qp = make_solver(problem);
    qp.stage(5).state_gradient = VectorXd::Zero(2);
    EXPECT_THAT(error_of(qp), HasSubstr("stage 5: q_5 (state_gradient) has 2 entries, expected 3"));
  }
  {
    StagewiseQp qp = make_solver(problem);
    qp.terminal_hessian()(0, 1) += 1.0;
    EXPECT_THAT(error_of(qp), HasSubstr("terminal stage: P_N (terminal_hessian) is not symmetric"));
  }
  {
    StagewiseQp qp = make_solver(problem);
    qp.stage(3).dynamics_offset(1) = std::nan("");
    EXPECT_THAT(error_of(qp),
                HasSubstr("stage 3: c_3 (dynamics_offset) has a non-finite entry (nan) at 1"));
  }
  {
    StagewiseQp qp = make_solver(problem);
    qp.stage(0).input_lower(1) = 1.0;
    qp.stage(0).input_upper(1) = 0.5;
    EXPECT_THAT(error_of(qp), HasSubstr("stage 0: input 1 has no feasible value"));
  }
  {
    // Checked by solve() after prepare() too: the one datum the split lets change.
    StagewiseQp qp = make_solver(problem);
    qp.prepare();
    qp.initial_state() = VectorXd::Zero(4);
    EXPECT_THAT(error_of(qp), HasSubstr("stage 0: dx_0 (initial_state) has 4 entries"));
  }
  EXPECT_THROW(StagewiseQp({0, 2, 1}), ConfigError);
  EXPECT_THROW(StagewiseQp({3, 2, 0}), ConfigError);
}

TEST(StagewiseQpTest, PrepareAndSolveDoNotAllocate) {
#if GAINSCHED_COUNTS_ALLOCATIONS
  // The benchmark's size and one large enough for Eigen's blocked matrix products.
  for (const auto& [N, n, m] : {std::tuple{20u, 4u, 2u}, {10u, 30u, 12u}}) {
    SCOPED_TRACE(testing::Message() << "N = " << N << ", n = " << n << ", m = " << m);
    Problem problem = random_problem(13, N, n, m);
    problem.initial_state *= 3.0;
    set_input_bounds(problem, -0.5, 0.5);
    StagewiseQp qp = make_solver(problem);
    const MatrixXd changed = 2.0 * problem.stages[0].state_hessian;
    allocations = 0;
    counting_allocations = true;
    const StagewiseQpOutcome cold = qp.solve();
    qp.stage(0).state_hessian = changed;  // same size: a copy into the existing storage
    qp.shift_active_set();
    qp.prepare();
    const StagewiseQpOutcome warm = qp.solve();
    qp.clear_active_set();
    qp.solve();
    counting_allocations = false;
    EXPECT_EQ(allocations.load(), 0);
    EXPECT_GT(cold.active_bounds, 0u);
    EXPECT_EQ(warm.status, StagewiseQpStatus::solved);
  }
  // The counter counts: resizing allocates.
  StagewiseQp qp({2, 2, 1});
  allocations = 0;
  counting_allocations = true;
  qp.resize({3, 2, 1});
  counting_allocations = false;
  EXPECT_GT(allocations.load(), 0);
#else
  GTEST_SKIP() << "the sanitizers replace malloc: allocations are not counted";
#endif
}

}  // namespace
}  // namespace gs
