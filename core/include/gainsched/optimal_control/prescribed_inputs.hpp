#pragma once
// A controller that applies a given input sequence, whatever it observes: how the optimal bound
// (`analyze optimal`) is replayed, and the `open_loop` plugin's engine.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <vector>

#include "gainsched/controller.hpp"

namespace gs {

/// The inputs of each sub-episode, step by step: sub_episodes[i][k * input_count + j] is input j
/// at step k of sub-episode i. Past its end a sub-episode holds its last step's inputs; a
/// sub-episode beyond the last given runs the last one's sequence.
struct InputSequence {
  std::size_t input_count = 0;
  std::vector<std::vector<double>> sub_episodes;
};

/// Reads a CSV with a header naming `step`, every input of `plant` and, optionally,
/// `sub_episode` (0 if absent); other columns (a trajectory's) are ignored, so the inputs.csv of
/// `analyze optimal` and the trajectory.csv of `simulate` both work. Rows of a sub-episode must
/// come in step order from 0. ConfigError naming the file, line and column otherwise.
InputSequence read_input_sequence(const std::filesystem::path& csv, const Plant& plant);

class PrescribedInputs final : public Controller {
 public:
  /// ConfigError when the sequence is empty or its rows do not have input_count values.
  explicit PrescribedInputs(InputSequence sequence);

  std::unique_ptr<Controller> clone() const override;
  void reset() override {}
  void compute(const Observation& observation, std::span<double> inputs) override;
  ParameterSpace parameter_space() const override { return {}; }
  std::vector<double> parameters() const override { return {}; }
  void set_parameters(std::span<const double> values) override;

  const InputSequence& sequence() const { return sequence_; }

 private:
  InputSequence sequence_;
};

}  // namespace gs
