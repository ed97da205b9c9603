// A stiff plant: a fast first-order lag (rate k_fast, 1e4 1/s) feeding a slow one (time constant
// 1 s), x1' = k_fast (u - x1), x2' = x1 - x2. Over a control interval of 0.1 s an explicit pair
// needs at least k_fast dt / 3.3 = 300 steps for stability alone, where BDF takes a few: the
// plant the model-integrator rule (gainsched/integrator_choice.hpp) must give cvode_bdf.
#include "gainsched/config.hpp"
#include "gainsched/plugin.hpp"

namespace {

class StiffPlant final : public gs::Plant {
 public:
  explicit StiffPlant(const gs::PlantArgs& args) {
    args.settings.allow_only({});
    declare_state({"fast", "1", "the fast lag's output", 0.0});
    declare_state({"slow", "1", "the slow lag's output", 0.0});
    declare_input({"u", "1", "the input", -2.0, 2.0, 0.0});
    declare_parameter({"k_fast", "1/s", "the fast lag's rate", 1.0e4});
  }
  std::string_view time_unit() const override { return "s"; }
  void derivatives(double, std::span<const double> x, const gs::PlantInputs& held,
                   std::span<double> dxdt) const override {
    dxdt[0] = held.parameters[0] * (held.inputs[0] - x[0]);
    dxdt[1] = x[0] - x[1];
  }
};

}  // namespace

GAINSCHED_EXPORT_PLANT(StiffPlant, "stiff", "0.0.1",
                       "x1' = k (u - x1), x2' = x1 - x2 with k = 1e4: two time scales")
