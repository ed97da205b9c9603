// The nmpc controller and the shooting solver behind it, on the first_order plant
// (x' = (K u - x) / tau, u in [-10, 10]), whose exact discretisation is known:
//   x_{k+1} = a x_k + b u_k,  a = exp(-dt / tau),  b = K (1 - a).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <thread>

#include "first_order_nmpc.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/error.hpp"
#include "gainsched/optimal_control/shooting_solver.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

constexpr double kDt = 0.1;
constexpr double kTau = 0.5;
constexpr double kGain = 2.0;
constexpr double kSetpointWeight = 1.0;
constexpr double kMoveWeight = 0.01;
const double kA = std::exp(-kDt / kTau);
const double kB = kGain * (1.0 - kA);

std::string experiment_text(const std::string& nmpc_settings, double setpoint,
                            std::size_t steps = 10) {
  return testing::first_order_nmpc_experiment("", R"(scenarios:
  step: {steps: )" + std::to_string(steps) + ", setpoints: {x: " +
                                                      std::to_string(setpoint) + R"(}}
controllers:
  mpc: {plugin: nmpc, settings: )" + nmpc_settings +
                                                      R"(}
)");
}

struct Rollout {
  Trajectory record;
  nlohmann::json statistics;
};

Rollout roll_out(const Experiment& experiment) {
  ClosedLoop loop(experiment.plant(), experiment.loop(), experiment.integrator(),
                  experiment.create_controller("mpc"));
  Rollout rollout{Trajectory(loop.trajectory_columns()), {}};
  loop.run(experiment.scenario("step"), 0, false, &rollout.record);
  rollout.statistics = loop.controller().statistics();
  return rollout;
}

using Matrix2 = std::array<std::array<double, 2>, 2>;

// The first move of the finite-horizon LQ problem nmpc solves, by the discrete Riccati
// recursion over z = [x - r, u_prev - u*] (u* = r / K holds x at r) and v = u - u*:
//   sum_{j=0}^{N-1} [w e_j^2 (j >= 1) + q (v_j - z_j[1])^2] + w e_N^2,  e = x - r.
double riccati_first_move(std::size_t horizon, double x0, double u_previous, double r) {
  const double w = kSetpointWeight;
  const double q = kMoveWeight;
  const Matrix2 A{{{kA, 0.0}, {0.0, 0.0}}};
  const std::array<double, 2> B{kB, 1.0};
  const std::array<double, 2> S{0.0, -q};  // cross term 2 z^T S v
  Matrix2 P{{{w, 0.0}, {0.0, 0.0}}};       // terminal: w e_N^2
  std::array<double, 2> K{};
  for (std::size_t j = horizon; j-- > 0;) {
    const double tracking = j >= 1 ? w : 0.0;
    const Matrix2 Q{{{tracking, 0.0}, {0.0, q}}};
    // P B, B^T P B, and B^T P A + S^T
    std::array<double, 2> PB{P[0][0] * B[0] + P[0][1] * B[1], P[1][0] * B[0] + P[1][1] * B[1]};
    const double BPB = B[0] * PB[0] + B[1] * PB[1];
    std::array<double, 2> BPA_S{};
    for (int c = 0; c < 2; ++c)
      BPA_S[c] = PB[0] * A[0][c] + PB[1] * A[1][c] + S[c];
    for (int c = 0; c < 2; ++c)
      K[c] = BPA_S[c] / (q + BPB);
    Matrix2 next{};
    for (int r0 = 0; r0 < 2; ++r0) {
      for (int c = 0; c < 2; ++c) {
        double APA = 0.0;
        for (int i = 0; i < 2; ++i) {
          for (int k = 0; k < 2; ++k)
            APA += A[i][r0] * P[i][k] * A[k][c];
        }
        next[r0][c] = Q[r0][c] + APA - BPA_S[r0] * K[c];
      }
    }
    P = next;
  }
  const double u_star = r / kGain;
  const std::array<double, 2> z{x0 - r, u_previous - u_star};
  return u_star - (K[0] * z[0] + K[1] * z[1]);
}

TEST(NmpcLinearQuadratic, TheFirstMoveIsTheRiccatiSolution) {
  for (const std::size_t horizon : {1u, 5u, 20u}) {
    SCOPED_TRACE(horizon);
    const auto experiment = Experiment::parse(
        experiment_text("{horizon: " + std::to_string(horizon) + ", tolerance: 1.0e-12}", 1.5),
        "lq.yaml");
    const Rollout rollout = roll_out(*experiment);
    const double first = rollout.record.at(0, rollout.record.column("u"));
    const double expected = riccati_first_move(horizon, 0.0, 0.0, 1.5);
    EXPECT_LT(std::abs(first), 10.0) << "an input bound is active: not the unconstrained LQ case";
    EXPECT_NEAR(first, expected, 1e-6);
    EXPECT_EQ(rollout.statistics["failures"], 0);
  }
}

TEST(NmpcLinearQuadratic, TheRiccatiRecursionOfTheTestIsRight) {
  // Horizon 1 by hand: minimise q u^2 + w (a x0 + b u - r)^2 from x0 = 0, u_prev = 0.
  const double r = 1.5;
  const double by_hand = kSetpointWeight * kB * r / (kMoveWeight + kSetpointWeight * kB * kB);
  EXPECT_NEAR(riccati_first_move(1, 0.0, 0.0, r), by_hand, 1e-14);
}

TEST(NmpcForcedFailure, AnIterationLimitOfOneIsCountedAndTheEpisodeCompletes) {
  const auto experiment =
      Experiment::parse(experiment_text("{horizon: 10, max_iterations: 1}", 4.0, 12), "fail.yaml");
  const Rollout rollout = roll_out(*experiment);
  ASSERT_EQ(rollout.record.rows(), 12u);
  EXPECT_EQ(rollout.statistics["solves"], 12);
  EXPECT_EQ(rollout.statistics["failures"], 12);
  EXPECT_EQ(rollout.statistics["iteration_limit"], 12);
  for (std::size_t k = 0; k < rollout.record.rows(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(rollout.record.at(k, rollout.record.column("nmpc_status")),
              static_cast<double>(SolveStatus::iteration_limit));
    // No plan ever: the previous inputs, u_{-1} = 0 (the nominal input), are kept.
    EXPECT_EQ(rollout.record.at(k, rollout.record.column("u")), 0.0);
  }
}

TEST(NmpcDeterminism, ClonesOnTwoThreadsGiveTheSerialTrajectoryBitForBit) {
  const auto experiment = Experiment::parse(
      experiment_text("{horizon: 15, control_horizon: 5}", 12.0, 25), "threads.yaml");
  const Rollout serial = roll_out(*experiment);
  Rollout parallel[2];
  std::thread first([&] { parallel[0] = roll_out(*experiment); });
  std::thread second([&] { parallel[1] = roll_out(*experiment); });
  first.join();
  second.join();
  for (const auto& rollout : parallel)
    EXPECT_EQ(rollout.record.values(), serial.record.values());
}

TEST(NmpcSettings, RefusesAControlHorizonLongerThanTheHorizon) {
  try {
    Experiment::parse(experiment_text("{horizon: 5, control_horizon: 6}", 1.0), "bad.yaml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("controllers.mpc.settings.control_horizon"));
    EXPECT_THAT(e.what(), HasSubstr("expected 1 to the horizon (5), got 6"));
  }
}

TEST(NmpcSettings, RefusesAnUnknownHessian) {
  try {
    Experiment::parse(experiment_text("{hessian: newton}", 1.0), "bad.yaml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("controllers.mpc.settings.hessian"));
    EXPECT_THAT(e.what(),
                HasSubstr("expected gauss_newton, exact, limited_memory or auto, got 'newton'"));
  }
}

// The three Hessians are three ways to the same optimum: on the linear plant, the same first
// move (the Riccati one) from each.
TEST(NmpcHessian, EveryApproximationReachesTheRiccatiFirstMove) {
  for (const std::string hessian : {"gauss_newton", "exact", "limited_memory", "auto"}) {
    SCOPED_TRACE(hessian);
    const auto experiment = Experiment::parse(
        experiment_text("{horizon: 5, tolerance: 1.0e-12, hessian: " + hessian + "}", 1.5),
        "hessian.yaml");
    const Rollout rollout = roll_out(*experiment);
    EXPECT_NEAR(rollout.record.at(0, rollout.record.column("u")),
                riccati_first_move(5, 0.0, 0.0, 1.5), 1e-6);
    EXPECT_EQ(rollout.statistics["failures"], 0);
  }
}

// --- the shooting solver with active input bounds

ShootingSettings bounded_settings(std::size_t horizon) {
  ShootingSettings s;
  s.horizon = horizon;
  s.dt = kDt;
  s.controlled_states = {0};
  s.setpoint_error = {kSetpointWeight};
  s.input_change = {kMoveWeight};
  s.integrator = {IntegrationMethod::dopri5, 1e-12, 1e-12, 50000};
  s.tolerance = 1e-10;
  return s;
}

// The objective on the exact discretisation.
double exact_cost(const std::vector<double>& u, double r, double terminal_weight) {
  double x = 0.0;
  double before = 0.0;
  double cost = 0.0;
  for (std::size_t j = 0; j < u.size(); ++j) {
    cost += kMoveWeight * (u[j] - before) * (u[j] - before);
    before = u[j];
    x = kA * x + kB * u[j];
    const double c = j + 1 == u.size() ? terminal_weight : 1.0;
    cost += c * kSetpointWeight * (r - x) * (r - x);
  }
  return cost;
}

TEST(ShootingSolverBounds, ActiveInputBoundsHoldAndTheKktConditionsAreMet) {
  const auto experiment = Experiment::parse(experiment_text("{}", 1.0), "kkt.yaml");
  const std::size_t horizon = 12;
  ShootingSolver solver(experiment->plant(), bounded_settings(horizon));
  solver.parameters()[0] = kGain;
  solver.parameters()[1] = kTau;
  // x from 0 to 18 needs u = 9 at steady state, and more than the bound 10 to get there fast.
  const double r = 18.0;
  for (double& v : solver.setpoints())
    v = r;
  solver.guess_constant();
  const SolveOutcome outcome = solver.solve();
  ASSERT_EQ(outcome.status, SolveStatus::solved) << outcome.message;
  EXPECT_LE(outcome.dual_infeasibility, 1e-10);
  EXPECT_LE(outcome.constraint_violation, 1e-10);
  EXPECT_LE(outcome.complementarity, 1e-10);

  const std::vector<double> u(solver.inputs().begin(), solver.inputs().end());
  std::size_t active = 0;
  for (std::size_t j = 0; j < horizon; ++j) {
    SCOPED_TRACE(j);
    EXPECT_LE(u[j], 10.0);
    EXPECT_GE(u[j], -10.0);
    // KKT on the exact model: the reduced gradient dJ/du_j equals the upper bound's
    // multiplier (z_U - z_L = -dJ/du), zero where the bound is not active.
    std::vector<double> plus = u;
    std::vector<double> minus = u;
    const double h = 1e-6;
    plus[j] += h;
    minus[j] -= h;
    const double gradient = (exact_cost(plus, r, 1.0) - exact_cost(minus, r, 1.0)) / (2 * h);
    const double multiplier =
        solver.input_upper_multipliers()[j] - solver.input_lower_multipliers()[j];
    EXPECT_NEAR(gradient, -multiplier, 1e-5);
    if (u[j] > 10.0 - 1e-7) {
      ++active;
      EXPECT_GT(multiplier, 1e-3) << "an active upper bound must hold the cost back";
    } else {
      EXPECT_NEAR(gradient, 0.0, 1e-5);
    }
  }
  EXPECT_GE(active, 2u) << "the test means to have active bounds";
  EXPECT_LT(active, horizon) << "and free moves";
}

}  // namespace
}  // namespace gs
