// A plant whose time unit is not one of gs::kTimeUnits: the loader must refuse it, naming the
// plugin, the unit it declared and the ones it may.
#include "gainsched/config.hpp"
#include "gainsched/plugin.hpp"

namespace {

class TimelessPlant final : public gs::Plant {
 public:
  explicit TimelessPlant(const gs::PlantArgs& args) {
    args.settings.allow_only({});
    declare_state({"x", "1", "output", 0.0});
    declare_input({"u", "1", "input", -1.0, 1.0, 0.0});
  }
  std::string_view time_unit() const override { return "minutes"; }
  void derivatives(double, std::span<const double> x, const gs::PlantInputs& held,
                   std::span<double> dxdt) const override {
    dxdt[0] = held.inputs[0] - x[0];
  }
};

}  // namespace

GAINSCHED_EXPORT_PLANT(TimelessPlant, "timeless", "0.0.1", "declares the time unit 'minutes'")
