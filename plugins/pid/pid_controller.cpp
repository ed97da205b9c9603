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
#include "gainsched/plant.hpp"
#include "gainsched/plugin.hpp"

namespace gs::plugins {
namespace {

constexpr std::array<const char*, 3> kGainNames{"kp", "tau_i", "tau_d"};
// Used when a loop gives no bounds and the gains are physical: wide, but finite so that an
// optimizer has a box to search.
constexpr std::array<std::array<double, 2>, 3> kDefaultBounds{{{-100.0, 100.0}, {0.01, 1000.0}, {0.0, 100.0}}};

class PidController final : public Controller {
 public:
  explicit PidController(const ControllerArgs& args) {
    const ConfigNode& s = args.settings;
    s.allow_only({"form", "parameterisation", "derivative_sign", "tau_i_offset", "loops"});
    PidOptions options;
    if (auto form = s.find("form")) {
      options.form = form->as_choice({"velocity", "position"}) == "velocity" ? PidForm::velocity
                                                                             : PidForm::position;
    }
    if (auto p = s.find("parameterisation")) {
      normalised_ = p->as_choice({"physical", "normalised"}) == "normalised";
    }
    if (auto sign = s.find("derivative_sign")) {
      options.derivative_sign = sign->as_double();
      if (options.derivative_sign != 1.0 && options.derivative_sign != -1.0) {
        sign->fail_expected("1 or -1");
      }
    }
    if (auto offset = s.find("tau_i_offset")) {
      options.tau_i_offset = offset->as_double();
      if (options.tau_i_offset < 0.0) offset->fail_expected("a non-negative number");
    }

    const ConfigNode loops = s["loops"];
    if (loops.size() == 0) loops.fail("expected at least one loop");
    std::vector<PidLoop> pid_loops;
    std::vector<bool> input_used(args.plant.input_count(), false);
    std::vector<double> initial;
    for (std::size_t i = 0; i < loops.size(); ++i) {
      const ConfigNode loop = loops.at(i);
      loop.allow_only({"measured", "input", "kp", "tau_i", "tau_d", "bounds"});
      const ConfigNode measured = loop["measured"];
      const std::string measured_name = measured.as_string();
      PidLoop pid_loop;
      pid_loop.setpoint_index = args.loop.controlled_index(measured_name, measured);
      pid_loop.state_index = args.loop.controlled_states[pid_loop.setpoint_index];
      const ConfigNode input = loop["input"];
      try {
        pid_loop.input_index = args.plant.input_index(input.as_string());
      } catch (const ConfigError& e) {
        input.fail(e.what());
      }
      if (input_used[pid_loop.input_index]) {
        input.fail(fmt::format("input '{}' is already manipulated by another loop", input.as_string()));
      }
      input_used[pid_loop.input_index] = true;
      pid_loops.push_back(pid_loop);

      const auto bounds = loop.find("bounds");
      if (bounds) bounds->allow_only({"kp", "tau_i", "tau_d"});
      for (std::size_t g = 0; g < kGainNames.size(); ++g) {
        double low = kDefaultBounds[g][0];
        double high = kDefaultBounds[g][1];
        if (bounds && bounds->has(kGainNames[g])) {
          const ConfigNode range = (*bounds)[kGainNames[g]];
          const auto values = range.as_doubles();
          if (values.size() != 2) range.fail_expected("[low, high]");
          low = values[0];
          high = values[1];
          if (!(low < high)) {
            range.fail(fmt::format("expected low < high, found [{}, {}]", low, high));
          }
        } else if (normalised_) {
          loop.fail(fmt::format("normalised gains need bounds.{} for this loop", kGainNames[g]));
        }
        if (g == 1 && low + options.tau_i_offset <= 0.0) {
          (bounds && bounds->has("tau_i") ? (*bounds)["tau_i"] : loop)
              .fail(fmt::format("tau_i may reach {} but tau_i + tau_i_offset must stay positive "
                                "(tau_i_offset is {})",
                                low, options.tau_i_offset));
        }
        const ConfigNode gain = loop[kGainNames[g]];
        const double value = gain.as_double();
        if (value < low || value > high) {
          gain.fail(fmt::format("{} is outside its bounds [{}, {}]", value, low, high));
        }
        space_.names.push_back(fmt::format("{}.{}", measured_name, kGainNames[g]));
        space_.lower.push_back(normalised_ ? -1.0 : low);
        space_.upper.push_back(normalised_ ? 1.0 : high);
        gain_low_.push_back(low);
        gain_high_.push_back(high);
        initial.push_back(normalised_ ? to_unit_interval(value, low, high) : value);
        signal_names_.push_back(fmt::format("{}_{}", kGainNames[g], measured_name));
      }
    }
    std::vector<double> lower;
    std::vector<double> upper;
    for (const auto& u : args.plant.inputs()) {
      lower.push_back(u.lower);
      upper.push_back(u.upper);
    }
    layer_ = PidLayer(std::move(pid_loops), options, std::move(lower), std::move(upper));
    gains_.resize(layer_.loops().size());
    signals_.resize(space_.size());
    set_parameters(initial);
  }

  std::unique_ptr<Controller> clone() const override {
    return std::make_unique<PidController>(*this);
  }
  std::size_t history_depth() const override { return 1; }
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
      throw ConfigError(fmt::format("pid: expected {} parameters, got {}", space_.size(),
                                    values.size()));
    }
    parameters_.assign(values.begin(), values.end());
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (!std::isfinite(values[i])) {
        throw ConfigError(fmt::format("pid: parameter {} ({}) is not finite", i, space_.names[i]));
      }
      signals_[i] = normalised_ ? from_unit_interval(values[i], gain_low_[i], gain_high_[i])
                                : values[i];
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
