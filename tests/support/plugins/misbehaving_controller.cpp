// A proportional controller that breaks one rule of the controller contract, chosen by `fault`:
//   none           keeps every rule
//   short_signals  signals() has 1 value, signal_names() names 4
//   long_signals   signals() has 2 values, signal_names() names 1
//   huge_history   history_depth() asks for 10^12 steps
//   reversed_box   parameter_space() has lower > upper
//   throw_int      compute() throws an int at step 3
//   abort          compute() calls abort() at step 3
#include <array>
#include <cstdlib>
#include <string>

#include "gainsched/config.hpp"
#include "gainsched/loop_settings.hpp"
#include "gainsched/observation.hpp"
#include "gainsched/plugin.hpp"

namespace {

class MisbehavingController final : public gs::Controller {
 public:
  explicit MisbehavingController(const gs::ControllerArgs& args)
      : fault_(args.settings.get_string("fault", "none")),
        state_(args.loop.controlled_states.at(0)) {
    args.settings.allow_only({"fault"});
  }
  std::unique_ptr<gs::Controller> clone() const override {
    return std::make_unique<MisbehavingController>(*this);
  }
  std::size_t history_depth() const override {
    return fault_ == "huge_history" ? 1'000'000'000'000ULL : 1;
  }
  void reset() override {}
  void compute(const gs::Observation& observation, std::span<double> inputs) override {
    if (observation.step() == 3 && fault_ == "throw_int")
      throw 7;
    if (observation.step() == 3 && fault_ == "abort")
      std::abort();
    inputs[0] = kp_ * (observation.setpoint()[0] - observation.measurement(0)[state_]);
    signals_[0] = inputs[0];
  }
  std::vector<std::string> signal_names() const override {
    if (fault_ == "short_signals")
      return {"s0", "s1", "s2", "s3"};
    return {"s0"};
  }
  std::span<const double> signals() const override {
    return {signals_.data(), fault_ == "long_signals" ? 2U : 1U};
  }
  gs::ParameterSpace parameter_space() const override {
    if (fault_ == "reversed_box")
      return {{"kp"}, {5.0}, {0.0}};
    return {{"kp"}, {0.0}, {5.0}};
  }
  std::vector<double> parameters() const override { return {kp_}; }
  void set_parameters(std::span<const double> values) override { kp_ = values[0]; }

 private:
  std::string fault_;
  std::size_t state_;
  double kp_ = 1.0;
  std::array<double, 2> signals_{};
};

}  // namespace

GAINSCHED_EXPORT_CONTROLLER(MisbehavingController, "misbehaving_controller", "0.0.1",
                            "a proportional controller that breaks the rule its settings name")
