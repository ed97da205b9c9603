// A controller that throws at a given step: the closed loop must report it with the plugin's
// name instead of going down.
#include <stdexcept>
#include <string>

#include "gainsched/config.hpp"
#include "gainsched/plugin.hpp"

namespace {

class ThrowingController final : public gs::Controller {
 public:
  explicit ThrowingController(const gs::ControllerArgs& args)
      : fail_at_(args.settings.get_size("fail_at_step", 3)) {
    args.settings.allow_only({"fail_at_step"});
  }
  std::unique_ptr<gs::Controller> clone() const override {
    return std::make_unique<ThrowingController>(*this);
  }
  void reset() override {}
  void compute(const gs::Observation& observation, std::span<double>) override {
    if (observation.step() == fail_at_) throw std::runtime_error("division by zero in the policy");
  }
  gs::ParameterSpace parameter_space() const override { return {}; }
  std::vector<double> parameters() const override { return {}; }
  void set_parameters(std::span<const double>) override {}

 private:
  std::size_t fail_at_;
};

}  // namespace

GAINSCHED_EXPORT_CONTROLLER(ThrowingController, "throwing_controller", "0.0.1",
                            "throws during a step")
