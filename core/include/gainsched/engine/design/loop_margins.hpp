#pragma once
// Linear analysis of one PID loop as the engine runs it: in discrete time, because the PID law
// (pid_law.hpp) acts on samples y_k = x(k dt) and holds u_k over [k dt, (k + 1) dt).
//
// The plant dx/dt = A x + b u(t - theta), y = c x, sampled with the zero-order hold and a total
// delay theta = N dt + m (0 <= m < dt; the loop's input delay is N whole steps, m = 0) is
//     x_{k+1} = Phi x_k + gamma0 u_{k-N} + gamma1 u_{k-N-1},
//     Phi = e^{A dt}, gamma0 = int_0^{dt-m} e^{A s} ds b, gamma1 = e^{A (dt-m)} int_0^m e^{A s} ds
//     b
// (the modified z-transform: Franklin, Powell and Workman, Digital Control of Dynamic Systems,
// section 4.3.4), so G(z) = c (zI - Phi)^{-1} (gamma0 + gamma1 z^{-1}) z^{-N}.
// The PID law, velocity or position form (the same linear law away from the input bounds), is
//     u_k = u_{k-1} + q0 e_k + q1 e_{k-1} + q2 e_{k-2},  C(z) = (q0 + q1 z^-1 + q2 z^-2)/(1 -
//     z^-1), q0 = kp + kp dt/(tau_i + tau_i_offset) + D, q1 = -kp - 2 D, q2 = D, D =
//     derivative_sign kp tau_d / dt
// (no derivative filter: the law has none). The loop transfer function is L(z) = C(z) G(z), with
// e = r - y (negative feedback), evaluated on z = e^{j w dt}, 0 < w <= pi/dt (the Nyquist
// frequency): the margins are those of the sampled loop, which with its hold and its
// backward-difference integral differ from the continuous loop's by what sampling costs.
//
// Margins (the other loops of a multi-loop controller open):
//   gain margin    the smallest 1/|L| over the phase crossovers (phase -180 deg mod 360, the
//                  Nyquist frequency included) where |L| < 1 (infinite without one);
//   phase margin   180 deg + the phase at the gain crossovers (|L| = 1), the smallest;
//   delay margin   the smallest phase margin / crossover frequency over the gain crossovers: the
//                  extra (continuous) dead time that destabilises the loop;
//   Ms             max |1/(1 + L)| over the frequencies.
// Closed-loop stability is decided by the eigenvalues of the closed loop's state-space matrix
// (spectral radius < 1), not by the margins.

#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "gainsched/pid_law.hpp"

namespace gs::design {

/// The sampled plant of one loop (the header's Phi, gamma0, gamma1, c, N).
struct SampledPlant {
  double dt = 0.0;
  Eigen::MatrixXd phi;
  Eigen::VectorXd gamma0;
  Eigen::VectorXd gamma1;
  Eigen::RowVectorXd c;
  std::size_t delay_steps = 0;  ///< N
};

/// The zero-order-hold sampling of dx/dt = a x + b u(t - delay), y = c x at `dt` (> 0;
/// delay >= 0). A may be singular (an integrating plant). The states the input does not reach,
/// or that do not reach the output, through the nonzero entries of A and b are left out first:
/// they are modes of the plant the loop neither moves nor sees (hidden modes, which the closed
/// loop's eigenvalues would otherwise show unchanged).
SampledPlant sample_plant(const Eigen::MatrixXd& a, const Eigen::VectorXd& b,
                          const Eigen::RowVectorXd& c, double delay, double dt);

/// K e^{-theta s}/(tau s + 1) sampled at dt (tau > 0): the first order plus dead time.
SampledPlant sample_foptd(double gain, double time_constant, double dead_time, double dt);

/// The PID law's coefficients (the header's q0, q1, q2) for `gains` and `options` at dt.
struct DiscretePid {
  double q0 = 0.0;
  double q1 = 0.0;
  double q2 = 0.0;
};
DiscretePid discrete_pid(const PidGains& gains, const PidOptions& options, double dt);

struct LoopMargins {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double gain_margin = kInf;       ///< ratio (not dB); inf without a phase crossover
  double phase_crossover = kNaN;   ///< rad per time unit, where the gain margin is read
  double phase_margin_deg = kInf;  ///< inf without a gain crossover
  double gain_crossover = kNaN;    ///< rad per time unit, of the smallest phase margin
  double delay_margin = kInf;      ///< time units; 0 when a phase margin is negative
  double sensitivity_peak = kNaN;  ///< Ms
  double sensitivity_peak_frequency = kNaN;
  double spectral_radius = kNaN;  ///< of the closed loop's state-space matrix
  bool closed_loop_stable = false;
};

/// L(e^{j w dt}), one point of the Bode plot; the phase unwrapped along the frequencies, starting
/// in (-360, 0] deg at the lowest.
struct FrequencyPoint {
  double frequency = 0.0;  ///< w, rad per time unit
  double magnitude = 0.0;  ///< |L|
  double phase_deg = 0.0;
  double sensitivity = 0.0;  ///< |1/(1 + L)|
};

struct LoopAnalysis {
  LoopMargins margins;
  std::vector<FrequencyPoint> bode;  ///< log-spaced up to the Nyquist frequency
  /// Sampled at k dt, k = 0 ... : the plant's output for a unit input step at k = 0
  /// (open_loop_step), the closed loop's output and input for a unit setpoint step at k = 0 from
  /// rest (deviations, the input bounds ignored).
  std::vector<double> time;
  std::vector<double> open_loop_step;
  std::vector<double> closed_loop_step;
  std::vector<double> closed_loop_input;
};

struct LoopAnalysisOptions {
  std::size_t bode_points = 400;  ///< of the Bode plot (the margins use a finer search)
  /// Samples of the step responses; 0: enough for the slower of the plant and the closed loop to
  /// come within 0.1 % of rest (between 50 and 2000).
  std::size_t step_samples = 0;
};

/// The header's analysis of `plant` under the PID `pid`.
LoopAnalysis analyse_loop(const SampledPlant& plant, const DiscretePid& pid,
                          const LoopAnalysisOptions& options = {});

/// The closed loop's state-space matrix (plant state, past inputs, past errors), whose spectral
/// radius decides stability: what analyse_loop() judges the loop by.
Eigen::MatrixXd closed_loop_matrix(const SampledPlant& plant, const DiscretePid& pid);

}  // namespace gs::design
