// A first-order plant (x' = -x + u) whose state and input are named by its settings
// (`state: "a,b"`, `input: "u,1"`):
// names that come from a plugin, not from the experiment file, for the tests of names that
// collide with gainsched's own CSV columns or need quoting in CSV.
#include <string>

#include "gainsched/config.hpp"
#include "gainsched/plugin.hpp"

namespace {

class NamedBySettingsPlant final : public gs::Plant {
 public:
  explicit NamedBySettingsPlant(const gs::PlantArgs& args) {
    args.settings.allow_only({"state", "input"});
    declare_state({args.settings.get_string("state", "x"), "1", "output", 0.0});
    declare_input({args.settings.get_string("input", "u"), "1", "input", -10.0, 10.0, 0.0});
  }
  std::string_view time_unit() const override { return "s"; }
  void derivatives(double, std::span<const double> x, const gs::PlantInputs& held,
                   std::span<double> dxdt) const override {
    dxdt[0] = -x[0] + held.inputs[0];
  }
};

}  // namespace

GAINSCHED_EXPORT_PLANT(NamedBySettingsPlant, "named_by_settings", "0.0.1",
                       "a lag whose state and input are named by its settings")
