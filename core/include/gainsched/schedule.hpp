#pragma once
// A piecewise-constant signal over control steps: value v_i from step s_i until the next change.

#include <cstddef>
#include <vector>

namespace gs {

class ConfigNode;

class StepSchedule {
 public:
  StepSchedule() = default;
  /// A constant signal.
  explicit StepSchedule(double value);
  /// Changes at `start_steps` (strictly increasing, the first 0) to `values`.
  StepSchedule(std::vector<std::size_t> start_steps, std::vector<double> values);

  double at(std::size_t step) const;
  const std::vector<std::size_t>& start_steps() const { return start_steps_; }
  const std::vector<double>& values() const { return values_; }

 private:
  std::vector<std::size_t> start_steps_{0};
  std::vector<double> values_{0.0};
};

/// Reads a schedule written as
///   a number                                   constant;
///   {blocks: [v0, v1, ...], block_steps: n}    v_i from step i*n;
///   {steps: [s0, s1, ...], values: [v0, ...]}  v_i from step s_i (s0 = 0, increasing);
/// Changes at or beyond `horizon` steps are refused: they would never take effect.
StepSchedule parse_schedule(const ConfigNode& node, std::size_t horizon);

}  // namespace gs
