// The stage-wise QP solver (issue 29) at the size of the paper's NMPC: N = 20 stages, n = 4
// states, m = 2 inputs. The problem is the classic MPC example of two masses between three
// springs, the inputs forces on the masses bounded by |u| <= 0.5, started far enough out that
// the bounds hold over the first stages, with the LQR's DARE solution as the terminal cost. Run
//   build/bin/gainsched_stagewise_qp --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
// and read the medians (docs/mpc.md#the-stage-wise-qp-solver lists them).
#include <benchmark/benchmark.h>

#include <cstddef>

#include <Eigen/Dense>

#include "gainsched/optimal_control/stagewise_qp.hpp"

namespace gs::bench {
namespace {

constexpr std::size_t kHorizon = 20;
constexpr std::size_t kStates = 4;
constexpr std::size_t kInputs = 2;
constexpr double kDt = 0.5;

struct Discretised {
  Eigen::MatrixXd a, b;
};

// x = (p1, p2, v1, v2), unit masses and springs: exp(A dt) and its integral times B by their
// Taylor series, which converge fast at this dt.
Discretised masses_and_springs() {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(4, 4);
  a.topRightCorner(2, 2) = Eigen::MatrixXd::Identity(2, 2);
  a.bottomLeftCorner(2, 2) << -2.0, 1.0, 1.0, -2.0;
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(4, 2);
  b.bottomRows(2) = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd term = Eigen::MatrixXd::Identity(4, 4);
  Eigen::MatrixXd exponential = term;
  Eigen::MatrixXd integral = kDt * term;
  for (int j = 1; j < 30; ++j) {
    term = (term * a * kDt / j).eval();
    exponential += term;
    integral += term * kDt / (j + 1);
  }
  return {exponential, integral * b};
}

Eigen::MatrixXd dare(const Discretised& model, const Eigen::MatrixXd& q, const Eigen::MatrixXd& r) {
  Eigen::MatrixXd p = q;
  for (int iteration = 0; iteration < 10000; ++iteration) {
    const Eigen::MatrixXd bp = model.b.transpose() * p;
    const Eigen::MatrixXd gain = (r + bp * model.b).ldlt().solve(bp * model.a);
    p = q + model.a.transpose() * p * model.a - model.a.transpose() * p * model.b * gain;
    p = (0.5 * (p + p.transpose())).eval();
  }
  return p;
}

StagewiseQp masses_qp(bool bounded) {
  const Discretised model = masses_and_springs();
  const Eigen::MatrixXd q = Eigen::MatrixXd::Identity(kStates, kStates);
  const Eigen::MatrixXd r = 0.1 * Eigen::MatrixXd::Identity(kInputs, kInputs);
  StagewiseQp qp({kHorizon, kStates, kInputs});
  for (std::size_t k = 0; k < kHorizon; ++k) {
    StagewiseQpStage& stage = qp.stage(k);
    stage.state_hessian = q;
    stage.input_hessian = r;
    stage.state_jacobian = model.a;
    stage.input_jacobian = model.b;
    if (bounded) {
      stage.input_lower.setConstant(-0.5);
      stage.input_upper.setConstant(0.5);
    }
  }
  qp.terminal_hessian() = dare(model, q, r);
  qp.initial_state() << 1.0, -0.5, 0.0, 0.5;
  return qp;
}

void report(benchmark::State& state, const StagewiseQpOutcome& outcome) {
  state.counters["iterations"] = static_cast<double>(outcome.iterations);
  state.counters["active_bounds"] = static_cast<double>(outcome.active_bounds);
}

// Every solve from an empty working set: the first solve of a run, or one after a jump.
void BM_StagewiseQpColdStart(benchmark::State& state) {
  StagewiseQp qp = masses_qp(true);
  StagewiseQpOutcome outcome;
  for (auto _ : state) {
    qp.clear_active_set();
    outcome = qp.solve();
    benchmark::DoNotOptimize(qp.input(0).data());
  }
  report(state, outcome);
}
BENCHMARK(BM_StagewiseQpColdStart)->Unit(benchmark::kMicrosecond);

// From the previous solve's active set, the right one: one factorisation and one rollout, the
// usual case of a real-time iteration in closed loop.
void BM_StagewiseQpWarmStart(benchmark::State& state) {
  StagewiseQp qp = masses_qp(true);
  StagewiseQpOutcome outcome = qp.solve();
  for (auto _ : state) {
    outcome = qp.solve();
    benchmark::DoNotOptimize(qp.input(0).data());
  }
  report(state, outcome);
}
BENCHMARK(BM_StagewiseQpWarmStart)->Unit(benchmark::kMicrosecond);

// prepare() alone: the checks and the backward sweep, done before dx_0 is known; a warm solve
// minus this is the feedback delay of the real-time split.
void BM_StagewiseQpPrepare(benchmark::State& state) {
  StagewiseQp qp = masses_qp(true);
  qp.solve();
  for (auto _ : state) {
    qp.prepare();
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_StagewiseQpPrepare)->Unit(benchmark::kMicrosecond);

// Without bounds: one Riccati recursion and rollout, the floor of every solve.
void BM_StagewiseQpUnconstrained(benchmark::State& state) {
  StagewiseQp qp = masses_qp(false);
  StagewiseQpOutcome outcome;
  for (auto _ : state) {
    outcome = qp.solve();
    benchmark::DoNotOptimize(qp.input(0).data());
  }
  report(state, outcome);
}
BENCHMARK(BM_StagewiseQpUnconstrained)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace gs::bench

BENCHMARK_MAIN();
