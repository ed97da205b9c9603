// Loop margins of the sampled PID loop against theory. With a first order plus dead time
// K e^{-theta s}/(tau s + 1) under SIMC PI at tau_c = theta (kp = tau/(2 K theta), tau_i = tau for
// tau <= 8 theta) the continuous loop is L(s) = e^{-theta s}/(2 theta s): |L(jw)| = 1/(2 theta w),
// phase -90 deg - w theta, so the phase crosses -180 deg at w theta = pi/2 (GM = pi), the gain
// crosses 1 at w theta = 1/2 (PM = 90 - 28.648 = 61.352 deg) and the delay margin is
// (pi/2 - 1/2)/(1/(2 theta)) = 2.1416 theta. The sampled loop tends to these as dt/theta -> 0 and
// differs from them as the closed loop's eigenvalues and the exact sampled transfer function say.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "gainsched/engine/design/loop_margins.hpp"

namespace gs::design {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kGain = 2.0;
constexpr double kTheta = 1.0;
constexpr double kTau = 5.0;  // <= 8 theta: tau_i = tau cancels the lag

PidGains simc_at_tau_c_theta() {
  return {kTau / (2.0 * kGain * kTheta), kTau, 0.0};
}

double spectral_radius(const SampledPlant& plant, const DiscretePid& pid) {
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(closed_loop_matrix(plant, pid), false);
  return solver.eigenvalues().cwiseAbs().maxCoeff();
}

DiscretePid scaled(DiscretePid pid, double factor) {
  return {pid.q0 * factor, pid.q1 * factor, pid.q2 * factor};
}

// The continuous theory's Ms: max |1/(1 + L(jw))| by a dense search.
double continuous_sensitivity_peak() {
  double peak = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const double w = 1e-2 * std::pow(10.0, 3.0 * i / 200000.0);
    const std::complex<double> l = std::exp(std::complex<double>(0.0, -w * kTheta)) /
                                   std::complex<double>(0.0, 2.0 * kTheta * w);
    peak = std::max(peak, 1.0 / std::abs(1.0 + l));
  }
  return peak;
}

TEST(LoopMargins, PidCoefficientsAreTheVelocityLaw) {
  // u_k - u_{k-1} = kp (e_k - e_{k-1}) + kp/(tau_i + offset) dt e_k
  //                 + sign kp tau_d (e_k - 2 e_{k-1} + e_{k-2})/dt.
  const DiscretePid q = discrete_pid({2.0, 4.0, 0.5}, {PidForm::velocity, -1.0, 1.0}, 0.1);
  const double d = -1.0 * 2.0 * 0.5 / 0.1;
  EXPECT_DOUBLE_EQ(q.q0, 2.0 + 2.0 / 5.0 * 0.1 + d);
  EXPECT_DOUBLE_EQ(q.q1, -2.0 - 2.0 * d);
  EXPECT_DOUBLE_EQ(q.q2, d);
}

TEST(LoopMargins, SampledFirstOrderIsTheZeroOrderHoldModel) {
  // K (1 - a) z^{-N-1}/(1 - a z^{-1}), a = e^{-dt/tau}, for theta = N dt.
  const SampledPlant p = sample_foptd(kGain, kTau, 0.3, 0.1);
  EXPECT_EQ(p.delay_steps, 3u);
  EXPECT_NEAR(p.phi(0, 0), std::exp(-0.1 / kTau), 1e-14);
  EXPECT_NEAR(p.gamma0(0), kGain * (1.0 - std::exp(-0.1 / kTau)), 1e-14);
  EXPECT_NEAR(p.gamma1(0), 0.0, 1e-14);
  // A quarter step more: gamma0 holds for 3/4 of the interval, gamma1 the rest, delayed.
  const SampledPlant q = sample_foptd(kGain, kTau, 0.325, 0.1);
  EXPECT_EQ(q.delay_steps, 3u);
  EXPECT_NEAR(q.gamma0(0), kGain * (1.0 - std::exp(-0.075 / kTau)), 1e-14);
  EXPECT_NEAR(q.gamma1(0), kGain * (std::exp(-0.075 / kTau) - std::exp(-0.1 / kTau)), 1e-14);
}

// Independent of analyse_loop's search: L(z) of the sampled FOPTD in closed form, searched on a
// dense linear grid.
struct BruteForce {
  double gain_margin, phase_margin_deg, sensitivity_peak;
};
BruteForce brute_force(double dt) {
  const auto n = static_cast<int>(std::lround(kTheta / dt));
  const double a = std::exp(-dt / kTau);
  const PidGains g = simc_at_tau_c_theta();
  const auto loop = [&](double w) {
    const std::complex<double> zi = std::polar(1.0, -w * dt);
    const std::complex<double> plant = kGain * (1.0 - a) * std::pow(zi, n + 1) / (1.0 - a * zi);
    const std::complex<double> pid = g.kp * (1.0 + dt / g.tau_i / (1.0 - zi));
    return pid * plant;
  };
  BruteForce r{0, 0, 0};
  double previous_phase = -90.0, previous_gain = 1e9;
  double unwrapped = -90.0;
  bool gm_done = false, pm_done = false;
  const int count = 100000;
  for (int i = 1; i <= count; ++i) {
    const double w = kPi / dt * i / count;
    const auto l = loop(w);
    const double angle = std::arg(l) * 180.0 / kPi;
    double step = angle - std::remainder(previous_phase, 360.0);
    step = std::remainder(step, 360.0);
    unwrapped = previous_phase + step;
    const double gain = std::abs(l);
    // Crossings interpolated linearly between the grid's neighbours.
    if (!pm_done && previous_gain >= 1.0 && gain < 1.0) {
      const double f = (previous_gain - 1.0) / (previous_gain - gain);
      r.phase_margin_deg = 180.0 + previous_phase + f * (unwrapped - previous_phase);
      pm_done = true;
    }
    if (!gm_done && previous_phase > -180.0 && unwrapped <= -180.0) {
      const double f = (previous_phase + 180.0) / (previous_phase - unwrapped);
      r.gain_margin = 1.0 / (previous_gain + f * (gain - previous_gain));
      gm_done = true;
    }
    r.sensitivity_peak = std::max(r.sensitivity_peak, 1.0 / std::abs(1.0 + l));
    previous_phase = unwrapped;
    previous_gain = gain;
  }
  return r;
}

TEST(LoopMargins, SimcPiOnFirstOrderPlusDeadTimeTendsToTheContinuousMargins) {
  const double gm = kPi;
  const double pm = 90.0 - 0.5 * 180.0 / kPi;  // 61.352 deg
  const double dm = (kPi / 2.0 - 0.5) * 2.0 * kTheta;
  const double ms = continuous_sensitivity_peak();
  EXPECT_NEAR(ms, 1.5905, 1e-4);  // the continuous theory's own peak
  // dt/theta = 1/5, 1/20, 1/100. Measured distances from the continuous margins (GM, PM, DM,
  // Ms): 0.345, 3.04 deg, 0.142 theta, 0.106 at 1/5; 0.091, 0.745 deg, 0.035 theta, 0.025 at 1/20;
  // 0.0185, 0.148 deg, 0.0070 theta, 0.0049 at 1/100: in proportion to dt. The tolerances are
  // per dt: |GM - pi| <= 2 dt/theta, |PM - 61.35 deg| <= 16 deg dt/theta, |DM - 2.14 theta| <=
  // 0.75 dt, |Ms - 1.59| <= 0.56 dt/theta.
  for (const int steps : {5, 20, 100}) {
    SCOPED_TRACE(steps);
    const double dt = kTheta / steps;
    const double ratio = dt / kTheta;
    const SampledPlant plant = sample_foptd(kGain, kTau, kTheta, dt);
    const DiscretePid pid = discrete_pid(simc_at_tau_c_theta(), {}, dt);
    const LoopAnalysis analysis = analyse_loop(plant, pid);
    const LoopMargins& m = analysis.margins;
    EXPECT_TRUE(m.closed_loop_stable);
    EXPECT_NEAR(m.gain_margin, gm, 2.0 * ratio);
    EXPECT_NEAR(m.phase_margin_deg, pm, 16.0 * ratio);
    EXPECT_NEAR(m.delay_margin, dm, 0.75 * dt);
    EXPECT_NEAR(m.sensitivity_peak, ms, 0.56 * ratio);
    EXPECT_NEAR(m.gain_crossover * kTheta, 0.5, 0.05 * ratio);
    EXPECT_NEAR(m.phase_crossover * kTheta, kPi / 2.0, 0.8 * ratio);
    // Sampling costs margin as the hold predicts: the continuous loop behind another half sample
    // of dead time (delta = dt/2) has GM = pi theta/(theta + delta), PM = 90 deg - (theta +
    // delta)/(2 theta) rad and DM = (pi - 1) theta - delta. The sampled loop loses at least that
    // and at most 1.5 times that (the rest: the integral's backward difference, the lag's pole no
    // longer cancelled exactly).
    const double delta = dt / 2.0;
    const double gm_hold = gm - kPi * kTheta / (kTheta + delta);
    const double pm_hold = delta / (2.0 * kTheta) * 180.0 / kPi;
    const double dm_hold = delta;
    for (const auto& [lost, hold] :
         {std::pair{gm - m.gain_margin, gm_hold}, std::pair{pm - m.phase_margin_deg, pm_hold},
          std::pair{dm - m.delay_margin, dm_hold}}) {
      EXPECT_GE(lost, hold);
      EXPECT_LE(lost, 1.5 * hold);
    }
    EXPECT_GT(m.sensitivity_peak, ms);

    // The sampled loop's own truth: its closed form on a dense grid ...
    const BruteForce exact = brute_force(dt);
    EXPECT_NEAR(m.gain_margin, exact.gain_margin, 1e-3 * exact.gain_margin);
    EXPECT_NEAR(m.phase_margin_deg, exact.phase_margin_deg, 0.01);
    EXPECT_NEAR(m.sensitivity_peak, exact.sensitivity_peak, 1e-4);
    // ... and its closed-loop eigenvalues: the PID scaled by the gain margin is on the stability
    // boundary, and whole steps of extra delay destabilise it exactly past the delay margin.
    EXPECT_NEAR(spectral_radius(plant, scaled(pid, m.gain_margin)), 1.0, 1e-6);
    EXPECT_LT(spectral_radius(plant, scaled(pid, 0.98 * m.gain_margin)), 1.0);
    EXPECT_GT(spectral_radius(plant, scaled(pid, 1.02 * m.gain_margin)), 1.0);
    const double margin_steps = m.delay_margin / dt;
    const double below = std::floor(margin_steps) * dt;
    const double above = std::ceil(margin_steps) * dt;
    EXPECT_LT(spectral_radius(sample_foptd(kGain, kTau, kTheta + below, dt), pid), 1.0);
    EXPECT_GT(spectral_radius(sample_foptd(kGain, kTau, kTheta + above, dt), pid), 1.0);
  }
}

TEST(LoopMargins, StepResponsesOfTheSampledLoop) {
  const double dt = 0.1;
  const SampledPlant plant = sample_foptd(kGain, kTau, kTheta, dt);
  const LoopAnalysis a = analyse_loop(plant, discrete_pid(simc_at_tau_c_theta(), {}, dt));
  ASSERT_GT(a.time.size(), 100u);
  // The open loop: nothing for theta + one sample, then K (1 - e^{-(t - theta)/tau}).
  for (std::size_t k = 0; k <= 10; ++k)
    EXPECT_EQ(a.open_loop_step[k], 0.0) << k;
  EXPECT_NEAR(a.open_loop_step[30], kGain * (1.0 - std::exp(-2.0 / kTau)), 1e-12);
  // The closed loop reaches the setpoint (integral action); its input the inverse gain.
  EXPECT_NEAR(a.closed_loop_step.back(), 1.0, 2e-3);
  EXPECT_NEAR(a.closed_loop_input.back(), 1.0 / kGain, 2e-3);
  // First input move: q0 times the unit error.
  EXPECT_NEAR(a.closed_loop_input[0], simc_at_tau_c_theta().kp * (1.0 + dt / kTau), 1e-12);
  // The Bode plot ends at the Nyquist frequency.
  EXPECT_NEAR(a.bode.back().frequency, kPi / dt, 1e-9);
}

TEST(LoopMargins, AnUnstableLoopIsSaidToBe) {
  const double dt = 0.1;
  const SampledPlant plant = sample_foptd(kGain, kTau, kTheta, dt);
  PidGains g = simc_at_tau_c_theta();
  g.kp *= 4.0;  // above the gain margin of about pi
  const LoopMargins m = analyse_loop(plant, discrete_pid(g, {}, dt)).margins;
  EXPECT_FALSE(m.closed_loop_stable);
  EXPECT_LT(m.phase_margin_deg, 0.0);
  EXPECT_EQ(m.delay_margin, 0.0);
}

}  // namespace
}  // namespace gs::design
