// A prescribed input sequence: drives the plant with given inputs whatever it observes (how
// `gainsched analyze optimal`'s bound is replayed through `simulate`; docs/mpc.md).
//
// settings:
//   inputs: results/optimal/inputs.csv   a CSV with `step`, optionally `sub_episode`, and one
//                                        column per plant input (other columns are ignored, so
//                                        a simulate trajectory.csv works), relative to this file
//   inputs: {u: [0.5, 1.0, 1.0]}         or inline: one list per plant input, the same length,
//                                        applied from step 0 of every sub-episode
// Past the end of its sequence, the last inputs are held.
#include <memory>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/controller.hpp"
#include "gainsched/error.hpp"
#include "gainsched/optimal_control/prescribed_inputs.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plugin.hpp"

namespace gs::plugins {
namespace {

InputSequence inline_sequence(const ConfigNode& node, const Plant& plant) {
  if (!node.is_map())
    node.fail_expected("a CSV file name or a mapping from input names to lists of values");
  InputSequence sequence;
  sequence.input_count = plant.input_count();
  std::vector<std::vector<double>> columns(plant.input_count());
  for (const auto& [name, values] : node.entries()) {
    std::size_t index = 0;
    try {
      index = plant.input_index(name);
    } catch (const ConfigError& e) {
      values.fail(e.what());
    }
    columns[index] = values.as_doubles();
  }
  std::size_t steps = 0;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i].empty())
      node.fail(fmt::format("no values for input '{}'", plant.inputs()[i].name));
    if (i > 0 && columns[i].size() != steps) {
      node.fail(fmt::format("input '{}' has {} values, input '{}' {}: expected the same length",
                            plant.inputs()[i].name, columns[i].size(), plant.inputs()[0].name,
                            steps));
    }
    steps = columns[i].size();
  }
  std::vector<double> rows;
  for (std::size_t k = 0; k < steps; ++k) {
    for (const auto& column : columns)
      rows.push_back(column[k]);
  }
  sequence.sub_episodes.push_back(std::move(rows));
  return sequence;
}

InputSequence read_sequence(const ControllerArgs& args) {
  const ConfigNode& s = args.settings;
  s.allow_only({"inputs"});
  const ConfigNode inputs = s["inputs"];
  if (inputs.is_map())
    return inline_sequence(inputs, args.plant);
  // Outside the try: a ConfigError of the node is located already, and failing again at the
  // same node would print its location twice.
  if (!inputs.is_scalar())
    inputs.fail_expected("a CSV file name or a mapping from input names to lists of values");
  const auto file = inputs.resolve_path(inputs.as_string());
  try {
    return read_input_sequence(file, args.plant);
  } catch (const ConfigError& e) {
    inputs.fail(e.what());
  }
}

class OpenLoopController final : public Controller {
 public:
  explicit OpenLoopController(const ControllerArgs& args) : inputs_(read_sequence(args)) {}

  std::unique_ptr<Controller> clone() const override {
    return std::make_unique<OpenLoopController>(*this);
  }
  // It reads no measurement: it runs with any sensors, or none.
  std::optional<std::vector<std::size_t>> observed_states() const override {
    return std::vector<std::size_t>{};
  }
  void reset() override { inputs_.reset(); }
  void compute(const Observation& observation, std::span<double> inputs) override {
    inputs_.compute(observation, inputs);
  }
  ParameterSpace parameter_space() const override { return {}; }
  std::vector<double> parameters() const override { return {}; }
  void set_parameters(std::span<const double> values) override { inputs_.set_parameters(values); }

 private:
  PrescribedInputs inputs_;
};

}  // namespace
}  // namespace gs::plugins

GAINSCHED_EXPORT_CONTROLLER(gs::plugins::OpenLoopController, "open_loop", "1.0.0",
                            "a prescribed input sequence, from a CSV or inline")
