// Pure RL: a policy network maps the observation features straight to plant inputs,
// u = (a + 1)/2 (high - low) + low for each network output a in [-1, 1].
//
// settings:
//   observation: {history: 3, measurements: {...}, setpoints: {...}}     (required)
//   network: {hidden: [128, 128], activation: relu, output_activation: tanh}  (required)
//   inputs: {Tc: [290, 400], Fin: [99, 105]}   (required) the inputs the network sets, each with
//       the range its output maps onto. Network output i drives the i-th of these inputs in the
//       plant's input order (not the order written), so layering an experiment's settings over a
//       preset cannot silently permute them. Inputs not listed keep their previous value.
//   weight_bounds: [low, high]                 (default [-10, 10], as for cirl)
//   policy: path/to/policy.json                (optional, as for cirl)
//
// Parameters: the network's flat weight vector. Signals: the raw actions a0, a1, ...
// save()/load(): the reference JSON format, plus a "gainsched" key of metadata that load ignores.
#include <algorithm>
#include <array>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/controller.hpp"
#include "gainsched/error.hpp"
#include "gainsched/network.hpp"
#include "gainsched/observation_features.hpp"
#include "gainsched/pid_law.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plugin.hpp"

namespace gs::plugins {
namespace {

class MlpController final : public Controller {
 public:
  explicit MlpController(const ControllerArgs& args) {
    const ConfigNode& s = args.settings;
    s.allow_only({"observation", "network", "inputs", "weight_bounds", "policy"});
    features_ = ObservationFeatures(s["observation"], args.plant, args.loop);

    const ConfigNode inputs = s["inputs"];
    if (!inputs.is_map() || inputs.keys().empty()) {
      inputs.fail_expected("a mapping from input names to [low, high], such as {Tc: [290, 400]}");
    }
    struct Output {
      std::size_t input;
      double low;
      double high;
    };
    std::vector<Output> outputs;
    for (const auto& name : inputs.keys()) {
      const ConfigNode range = inputs[name];
      std::size_t index = 0;
      try {
        index = args.plant.input_index(name);
      } catch (const ConfigError& e) {
        range.fail(e.what());
      }
      const auto [low, high] = range.as_range();
      outputs.push_back({index, low, high});
    }
    std::sort(outputs.begin(), outputs.end(),
              [](const Output& a, const Output& b) { return a.input < b.input; });
    for (const auto& o : outputs) {
      input_index_.push_back(o.input);
      input_low_.push_back(o.low);
      input_high_.push_back(o.high);
      output_names_.push_back(args.plant.inputs()[o.input].name);
    }
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      signal_names_.push_back(fmt::format("a{}", i));
    }

    network_ = Mlp(features_.size(), NetworkShape::from_config(s["network"]), outputs.size());
    double weight_low = -10.0;
    double weight_high = 10.0;
    if (auto wb = s.find("weight_bounds")) {
      const auto range = wb->as_range();
      weight_low = range[0];
      weight_high = range[1];
    }
    space_.names = network_.parameter_names();
    space_.lower.assign(network_.parameter_count(), weight_low);
    space_.upper.assign(network_.parameter_count(), weight_high);
    features_buffer_.assign(features_.size(), 0.0);
    actions_.assign(outputs.size(), 0.0);

    if (auto policy = s.find("policy")) {
      const nlohmann::json json = read_json_file(*policy);
      try {
        load(json);
      } catch (const ConfigError& e) {
        policy->fail(
            fmt::format("{}: {}", policy->resolve_path(policy->as_string()).string(), e.what()));
      }
    }
  }

  std::unique_ptr<Controller> clone() const override {
    return std::make_unique<MlpController>(*this);
  }
  std::size_t history_depth() const override { return features_.history_depth(); }
  std::optional<std::vector<std::size_t>> observed_states() const override {
    return features_.observed_states();
  }
  void reset() override {}

  void compute(const Observation& observation, std::span<double> inputs) override {
    features_.compute(observation, features_buffer_);
    network_.forward(features_buffer_, actions_);
    for (std::size_t i = 0; i < actions_.size(); ++i) {
      // A no-op behind tanh; with another output activation it keeps the input in its range.
      const double a = std::clamp(actions_[i], -1.0, 1.0);
      inputs[input_index_[i]] = from_unit_interval(a, input_low_[i], input_high_[i]);
    }
  }

  std::vector<std::string> signal_names() const override { return signal_names_; }
  std::span<const double> signals() const override { return actions_; }

  ParameterSpace parameter_space() const override { return space_; }
  std::vector<double> parameters() const override {
    const auto p = network_.parameters();
    return {p.begin(), p.end()};
  }
  void set_parameters(std::span<const double> values) override {
    try {
      network_.set_parameters(values);
    } catch (const ConfigError& e) {
      throw ConfigError(fmt::format("mlp: {}", e.what()));
    }
  }

  nlohmann::json save() const override {
    nlohmann::json json = network_.to_json();
    json["gainsched"] = {{"plugin", "mlp"},
                         {"inputs", features_.names()},
                         {"outputs", output_names_},
                         {"output_low", input_low_},
                         {"output_high", input_high_}};
    return json;
  }
  void load(const nlohmann::json& saved) override { network_.load_json(saved); }

 private:
  ObservationFeatures features_;
  Mlp network_;
  ParameterSpace space_;
  std::vector<std::size_t> input_index_;  // per network output, the plant input it sets
  std::vector<double> input_low_;
  std::vector<double> input_high_;
  std::vector<std::string> output_names_;
  std::vector<double> features_buffer_;
  std::vector<double> actions_;
  std::vector<std::string> signal_names_;
};

}  // namespace
}  // namespace gs::plugins

GAINSCHED_EXPORT_CONTROLLER(gs::plugins::MlpController, "mlp", "1.0.0",
                            "pure RL: a policy network sets the plant inputs directly")
