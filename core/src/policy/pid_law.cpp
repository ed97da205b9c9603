#include "gainsched/pid_law.hpp"

#include <algorithm>

namespace gs {

PidLayer::PidLayer(std::vector<PidLoop> loops, PidOptions options, std::vector<double> input_lower,
                   std::vector<double> input_upper)
    : loops_(std::move(loops)),
      options_(options),
      input_lower_(std::move(input_lower)),
      input_upper_(std::move(input_upper)),
      error_1_(loops_.size(), 0.0),
      error_2_(loops_.size(), 0.0),
      integral_(loops_.size(), 0.0),
      bias_(loops_.size(), 0.0) {}

void PidLayer::reset() {
  std::fill(error_1_.begin(), error_1_.end(), 0.0);
  std::fill(error_2_.begin(), error_2_.end(), 0.0);
  std::fill(integral_.begin(), integral_.end(), 0.0);
  started_ = false;
}

void PidLayer::compute(const Observation& observation, std::span<const PidGains> gains,
                       std::span<double> inputs) {
  const auto measurement = observation.measurement(0);
  const auto setpoint = observation.setpoint();
  const auto previous = observation.previous_inputs();
  const double dt = observation.dt();
  for (std::size_t i = 0; i < loops_.size(); ++i) {
    const PidLoop& loop = loops_[i];
    const PidGains& g = gains[i];
    const double e = setpoint[loop.setpoint_index] - measurement[loop.state_index];
    if (!started_) {
      error_1_[i] = e;
      error_2_[i] = e;
      bias_[i] = previous[loop.input_index];
    }
    const double lower = input_lower_[loop.input_index];
    const double upper = input_upper_[loop.input_index];
    const double integral_gain = g.kp / (g.tau_i + options_.tau_i_offset);
    double u = 0.0;
    if (options_.form == PidForm::velocity) {
      u = previous[loop.input_index] + g.kp * (e - error_1_[i]) + integral_gain * e * dt +
          options_.derivative_sign * g.kp * g.tau_d * (e - 2.0 * error_1_[i] + error_2_[i]) / dt;
    } else {
      const double derivative = options_.derivative_sign * g.kp * g.tau_d * (e - error_1_[i]) / dt;
      const double candidate_integral = integral_[i] + integral_gain * e * dt;
      u = bias_[i] + g.kp * e + candidate_integral + derivative;
      const bool pushes_up = integral_gain * e > 0.0;
      const bool winds_up = (u > upper && pushes_up) || (u < lower && !pushes_up);
      if (!winds_up) {
        integral_[i] = candidate_integral;
      } else {
        u = bias_[i] + g.kp * e + integral_[i] + derivative;
      }
    }
    inputs[loop.input_index] = std::clamp(u, lower, upper);
    error_2_[i] = error_1_[i];
    error_1_[i] = e;
  }
  started_ = true;
}

}  // namespace gs

namespace gs {

std::vector<std::size_t> PidLayer::observed_states() const {
  std::vector<std::size_t> states;
  for (const PidLoop& loop : loops_) {
    if (std::find(states.begin(), states.end(), loop.state_index) == states.end())
      states.push_back(loop.state_index);
  }
  return states;
}

}  // namespace gs
