// A plant with no manipulated input: Dahlquist's test equation x' = -k x, x(0) = 1, as the FMI
// Reference FMUs' Dahlquist model. It is simulated with an open_loop controller of `inputs: {}`,
// the explicit "no controller" (docs/mpc.md#open-loop); x(t) = exp(-k t) exactly.
#include "gainsched/config.hpp"
#include "gainsched/plugin.hpp"

namespace {

class InputFreePlant final : public gs::Plant {
 public:
  explicit InputFreePlant(const gs::PlantArgs& args) {
    args.settings.allow_only({});
    declare_state({"x", "1", "the decaying state", 1.0});
    declare_parameter({"k", "1/s", "decay rate", 1.0});
  }
  std::string_view time_unit() const override { return "s"; }
  void derivatives(double, std::span<const double> x, const gs::PlantInputs& held,
                   std::span<double> dxdt) const override {
    dxdt[0] = -held.parameters[0] * x[0];
  }
};

}  // namespace

GAINSCHED_EXPORT_PLANT(InputFreePlant, "input_free", "0.0.1",
                       "x' = -k x, no input (Dahlquist's test equation)")
