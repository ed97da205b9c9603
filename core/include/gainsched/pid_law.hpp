#pragma once
// The PID layer shared by every controller that ends in PID gains: the static PID, CIRL (gains
// from a network at every step) and gain tables (gains interpolated from a schedule).

#include <cstddef>
#include <span>
#include <vector>

#include "gainsched/observation.hpp"

namespace gs {

struct PidGains {
  double kp = 0.0;
  double tau_i = 1.0;  ///< integral time; the integral term is kp/tau_i * e * dt
  double tau_d = 0.0;  ///< derivative time
};

enum class PidForm {
  /// u_k = u_{k-1} + kp (e_k - e_{k-1}) + kp/tau_i e_k dt + kp tau_d (e_k - 2 e_{k-1} +
  /// e_{k-2})/dt.
  /// Saturation cannot wind it up: it integrates from the applied (clamped) input.
  velocity,
  /// u_k = u_0 + kp (e_k + I_k + tau_d (e_k - e_{k-1})/dt), I_k = sum e dt / tau_i, with
  /// conditional integration as anti-windup: I stops growing while the input is saturated in the
  /// direction the error pushes it.
  position,
};

struct PidOptions {
  PidForm form = PidForm::velocity;
  /// +1 is the textbook derivative term; the reference implementation subtracts it (-1).
  double derivative_sign = 1.0;
  /// Added to tau_i before dividing; the reference adds 1e-6 so that tau_i = 0 stays finite.
  double tau_i_offset = 0.0;
};

/// One loop: the controlled variable (index into the setpoints and the plant state it is)
/// and the input it manipulates.
struct PidLoop {
  std::size_t setpoint_index = 0;
  std::size_t state_index = 0;
  std::size_t input_index = 0;
};

/// Maps a in [-1, 1] linearly onto [low, high]: (a + 1)/2 (high - low) + low.
inline double from_unit_interval(double a, double low, double high) {
  return (a + 1.0) / 2.0 * (high - low) + low;
}
/// The inverse of from_unit_interval.
inline double to_unit_interval(double value, double low, double high) {
  return (value - low) / (high - low) * 2.0 - 1.0;
}

/// A multi-loop PID with its per-episode memory. compute() never allocates.
class PidLayer {
 public:
  PidLayer() = default;
  /// `input_lower`/`input_upper` are the plant's input bounds the outputs are clamped to.
  PidLayer(std::vector<PidLoop> loops, PidOptions options, std::vector<double> input_lower,
           std::vector<double> input_upper);

  void reset();
  /// Writes the inputs of every loop's input into `inputs` (others keep their value), with
  /// gains[i] for loop i. The first call after reset() takes the previous inputs as the bias and
  /// the current error as the past errors, so there is no derivative kick.
  void compute(const Observation& observation, std::span<const PidGains> gains,
               std::span<double> inputs);

  const std::vector<PidLoop>& loops() const { return loops_; }
  /// The states whose measurements the loops' errors are made of.
  std::vector<std::size_t> observed_states() const;
  const PidOptions& options() const { return options_; }

 private:
  std::vector<PidLoop> loops_;
  PidOptions options_;
  std::vector<double> input_lower_;
  std::vector<double> input_upper_;
  // Per loop, per episode.
  std::vector<double> error_1_;  // e_{k-1}
  std::vector<double> error_2_;  // e_{k-2}
  std::vector<double> integral_;
  std::vector<double> bias_;
  bool started_ = false;
};

}  // namespace gs
