// Multi-loop PID: each loop pairs a controlled variable with the input it manipulates.
//
// settings:
//   form: velocity | position          (default velocity)
//   parameterisation: physical | normalised
//       physical: the tunable parameters are the gains themselves, within their bounds;
//       normalised: each gain is a in [-1, 1] mapped linearly onto its bounds (the reference's
//       action space). Either way the YAML gives gains in physical units.
//   derivative_sign: 1 | -1            (default 1; the reference uses -1)
//   tau_i_offset: number >= 0          (default 0; the reference uses 1e-6)
//   loops:
//     - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
//        bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/controller.hpp"
#include "gainsched/error.hpp"
#include "gainsched/pid_law.hpp"
#include "gainsched/pid_settings.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plugin.hpp"

namespace gs::plugins {
namespace {

class PidController final : public Controller {
 public:
  explicit PidController(const ControllerArgs& args) {
    const ConfigNode& s = args.settings;
    s.allow_only({"form", "parameterisation", "derivative_sign", "tau_i_offset", "loops"});
    const PidOptions options = read_pid_options(s);
    if (auto p = s.find("parameterisation")) {
      normalised_ = p->as_choice({"physical", "normalised"}) == "normalised";
    }

    const auto loops =
        read_pid_loops(s["loops"], args, options,
                       normalised_ ? PidBoundsRule::normalised : PidBoundsRule::optional,
                       {"kp", "tau_i", "tau_d"});
    std::vector<PidLoop> pid_loops;
    std::vector<double> initial;
    for (const auto& loop : loops) {
      pid_loops.push_back(loop.loop);
      for (std::size_t g = 0; g < kPidGainNames.size(); ++g) {
        const auto [low, high] = loop.bounds[g];
        const ConfigNode gain = loop.node[kPidGainNames[g]];
        const double value = gain.as_double();
        if (value < low || value > high) {
          gain.fail(fmt::format("{} is outside its bounds [{}, {}]", value, low, high));
        }
        space_.names.push_back(fmt::format("{}.{}", loop.measured, kPidGainNames[g]));
        space_.lower.push_back(normalised_ ? -1.0 : low);
        space_.upper.push_back(normalised_ ? 1.0 : high);
        gain_low_.push_back(low);
        gain_high_.push_back(high);
        initial.push_back(normalised_ ? to_unit_interval(value, low, high) : value);
        signal_names_.push_back(fmt::format("{}_{}", kPidGainNames[g], loop.measured));
      }
    }
    auto [lower, upper] = input_bounds(args.plant);
    layer_ = PidLayer(std::move(pid_loops), options, std::move(lower), std::move(upper));
    gains_.resize(layer_.loops().size());
    signals_.resize(space_.size());
    set_parameters(initial);
  }

  std::unique_ptr<Controller> clone() const override {
    return std::make_unique<PidController>(*this);
  }
  std::size_t history_depth() const override { return 1; }
  std::optional<std::vector<std::size_t>> observed_states() const override {
    return layer_.observed_states();
  }
  void reset() override { layer_.reset(); }
  void compute(const Observation& observation, std::span<double> inputs) override {
    layer_.compute(observation, gains_, inputs);
  }
  std::vector<std::string> signal_names() const override { return signal_names_; }
  std::span<const double> signals() const override { return signals_; }

  ParameterSpace parameter_space() const override { return space_; }
  std::vector<double> parameters() const override { return parameters_; }
  void set_parameters(std::span<const double> values) override {
    if (values.size() != space_.size()) {
      throw ConfigError(
          fmt::format("pid: expected {} parameters, got {}", space_.size(), values.size()));
    }
    parameters_.assign(values.begin(), values.end());
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (!std::isfinite(values[i])) {
        throw ConfigError(fmt::format("pid: parameter {} ({}) is not finite", i, space_.names[i]));
      }
      signals_[i] =
          normalised_ ? from_unit_interval(values[i], gain_low_[i], gain_high_[i]) : values[i];
    }
    for (std::size_t loop = 0; loop < gains_.size(); ++loop) {
      gains_[loop] = PidGains{signals_[3 * loop], signals_[3 * loop + 1], signals_[3 * loop + 2]};
    }
  }

 private:
  bool normalised_ = false;
  PidLayer layer_;
  ParameterSpace space_;
  std::vector<double> gain_low_;
  std::vector<double> gain_high_;
  std::vector<double> parameters_;
  std::vector<PidGains> gains_;
  std::vector<std::string> signal_names_;
  std::vector<double> signals_;  // the physical gains, loop by loop
};

}  // namespace
}  // namespace gs::plugins

GAINSCHED_EXPORT_CONTROLLER(gs::plugins::PidController, "pid", "1.0.0",
                            "multi-loop PID, velocity or position form, with loop pairing")
