// Control-informed RL: a policy network chooses the PID gains at every step, and a PID layer turns
// them into inputs. At step k: features = observation features, a = network(features) in
// [-1, 1]^(3 loops), gain = (a + 1)/2 (high - low) + low within each loop's bounds, then the PID
// layer computes the inputs from the gains.
//
// settings:
//   observation: {history: 3, measurements: {Cb: [0, 1], ...}, setpoints: {...}}   (required)
//   network: {hidden: [16, 16], activation: relu, output_activation: tanh}           (required)
//   loops:                                                                           (required)
//     - {measured: Cb, input: Tc, bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
//   form: velocity | position          (default velocity)
//   derivative_sign: 1 | -1            (default 1; the reference uses -1)
//   tau_i_offset: number >= 0          (default 0; the reference uses 1e-6)
//   weight_bounds: [low, high]         (default [-10, 10]) the box an optimizer searches, for
//       every weight and bias alike. The reference's policies have |w| < 2.5 and its search
//       starts from U(-0.1, 0.1), so [-10, 10] is wide enough never to bind in practice while
//       giving box-based optimizers a finite scale.
//   policy: path/to/policy.json        (optional) weights to load now, in the reference JSON
//       format (see gainsched/network.hpp), resolved relative to the experiment file.
//
// Parameters: the network's flat weight vector (layer by layer, weights row-major then biases).
// Signals: the gains used (kp_Cb, tau_i_Cb, tau_d_Cb, kp_V, ...), then the raw actions a0, a1, ...
// save()/load(): the reference JSON format, plus a "gainsched" key of metadata that load ignores.
#include <algorithm>
#include <array>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/controller.hpp"
#include "gainsched/error.hpp"
#include "gainsched/network.hpp"
#include "gainsched/network_gain_policy.hpp"
#include "gainsched/observation_features.hpp"
#include "gainsched/pid_law.hpp"
#include "gainsched/pid_settings.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plugin.hpp"

namespace gs::plugins {
namespace {

class CirlController final : public Controller, public NetworkGainPolicy {
 public:
  explicit CirlController(const ControllerArgs& args) {
    const ConfigNode& s = args.settings;
    s.allow_only({"observation", "network", "loops", "form", "derivative_sign", "tau_i_offset",
                  "weight_bounds", "policy"});
    features_ = ObservationFeatures(s["observation"], args.plant, args.loop);
    const PidOptions options = read_pid_options(s);

    const ConfigNode loops = s["loops"];
    for (std::size_t i = 0; loops.is_sequence() && i < loops.size(); ++i) {
      for (const char* gain : kPidGainNames) {
        // A pid-style loop pasted in: say why rather than just "unknown key".
        if (auto fixed = loops.at(i).find(gain)) {
          fixed->fail(
              fmt::format("cirl loops take no fixed gains (the network sets {} at every "
                          "step within bounds.{})",
                          gain, gain));
        }
      }
    }
    // The network's actions are mapped onto the bounds, so every gain needs them.
    std::vector<PidLoop> pid_loops;
    for (const auto& loop : read_pid_loops(loops, args, options, PidBoundsRule::required, {})) {
      pid_loops.push_back(loop.loop);
      for (std::size_t g = 0; g < kPidGainNames.size(); ++g) {
        gain_low_.push_back(loop.bounds[g][0]);
        gain_high_.push_back(loop.bounds[g][1]);
        signal_names_.push_back(fmt::format("{}_{}", kPidGainNames[g], loop.measured));
      }
    }
    const std::size_t actions = gain_low_.size();
    for (std::size_t i = 0; i < actions; ++i)
      signal_names_.push_back(fmt::format("a{}", i));

    network_ = Mlp(features_.size(), NetworkShape::from_config(s["network"]), actions);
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

    auto [lower, upper] = input_bounds(args.plant);
    layer_ = PidLayer(std::move(pid_loops), options, std::move(lower), std::move(upper));
    features_buffer_.assign(features_.size(), 0.0);
    gains_.resize(layer_.loops().size());
    signals_.assign(signal_names_.size(), 0.0);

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
    return std::make_unique<CirlController>(*this);
  }
  std::size_t history_depth() const override { return features_.history_depth(); }
  std::optional<std::vector<std::size_t>> observed_states() const override {
    std::vector<std::size_t> states = features_.observed_states();
    for (const std::size_t x : layer_.observed_states()) {
      if (std::find(states.begin(), states.end(), x) == states.end())
        states.push_back(x);
    }
    return states;
  }
  void reset() override { layer_.reset(); }

  void compute(const Observation& observation, std::span<double> inputs) override {
    features_.compute(observation, features_buffer_);
    const std::size_t n = gain_low_.size();
    const std::span<double> actions(signals_.data() + n, n);
    network_.forward(features_buffer_, actions);
    for (std::size_t i = 0; i < n; ++i) {
      // A no-op behind tanh; with another output activation it keeps the gains in their bounds.
      const double a = std::clamp(actions[i], -1.0, 1.0);
      signals_[i] = from_unit_interval(a, gain_low_[i], gain_high_[i]);
    }
    for (std::size_t loop = 0; loop < gains_.size(); ++loop) {
      gains_[loop] = PidGains{signals_[3 * loop], signals_[3 * loop + 1], signals_[3 * loop + 2]};
    }
    layer_.compute(observation, gains_, inputs);
  }

  std::vector<std::string> signal_names() const override { return signal_names_; }
  std::span<const double> signals() const override { return signals_; }

  ParameterSpace parameter_space() const override { return space_; }
  std::vector<double> parameters() const override {
    const auto p = network_.parameters();
    return {p.begin(), p.end()};
  }
  void set_parameters(std::span<const double> values) override {
    try {
      network_.set_parameters(values);
    } catch (const ConfigError& e) {
      throw ConfigError(fmt::format("cirl: {}", e.what()));
    }
  }

  // NetworkGainPolicy: what behavioural cloning fits.
  const ObservationFeatures& features() const override { return features_; }
  const Mlp& network() const override { return network_; }
  std::vector<std::string> gain_names() const override {
    return {signal_names_.begin(),
            signal_names_.begin() + static_cast<std::ptrdiff_t>(gain_low_.size())};
  }
  std::span<const double> gain_low() const override { return gain_low_; }
  std::span<const double> gain_high() const override { return gain_high_; }

  nlohmann::json save() const override {
    nlohmann::json json = network_.to_json();
    const std::vector<std::string> outputs = gain_names();
    json["gainsched"] = {{"plugin", "cirl"},
                         {"inputs", features_.names()},
                         {"outputs", outputs},
                         {"gain_low", gain_low_},
                         {"gain_high", gain_high_}};
    return json;
  }
  void load(const nlohmann::json& saved) override { network_.load_json(saved); }

 private:
  ObservationFeatures features_;
  Mlp network_;
  PidLayer layer_;
  ParameterSpace space_;
  std::vector<double> gain_low_;  // per gain, loop by loop
  std::vector<double> gain_high_;
  std::vector<double> features_buffer_;
  std::vector<PidGains> gains_;
  std::vector<std::string> signal_names_;
  std::vector<double> signals_;  // the gains, then the actions
};

}  // namespace
}  // namespace gs::plugins

GAINSCHED_EXPORT_CONTROLLER(gs::plugins::CirlController, "cirl", "1.0.0",
                            "control-informed RL: a policy network sets PID gains at every step")
