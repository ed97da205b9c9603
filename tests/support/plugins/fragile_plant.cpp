// A first-order plant whose model breaks down (NaN derivatives) when its input exceeds 5: the
// integration fails, which training must absorb as a penalised evaluation.
#include <limits>

#include "gainsched/config.hpp"
#include "gainsched/plugin.hpp"

namespace {

class FragilePlant final : public gs::Plant {
 public:
  std::string_view time_unit() const override { return "s"; }
  explicit FragilePlant(const gs::PlantArgs& args) {
    args.settings.allow_only({});
    declare_state({"x", "1", "output", 0.0});
    declare_input({"u", "1", "input", -10.0, 10.0, 0.0});
  }
  void derivatives(double, std::span<const double> x, const gs::PlantInputs& held,
                   std::span<double> dxdt) const override {
    const double u = held.inputs[0];
    dxdt[0] = u > 5.0 ? std::numeric_limits<double>::quiet_NaN() : -x[0] + u;
  }
};

}  // namespace

GAINSCHED_EXPORT_PLANT(FragilePlant, "fragile", "0.0.1", "breaks down for u > 5")
