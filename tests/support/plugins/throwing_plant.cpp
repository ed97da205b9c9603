// A plant whose factory throws, or refuses its settings with a ConfigError, depending on them.
#include <stdexcept>

#include "gainsched/config.hpp"
#include "gainsched/plugin.hpp"

namespace {

class ThrowingPlant final : public gs::Plant {
 public:
  std::string_view time_unit() const override { return "s"; }
  explicit ThrowingPlant(const gs::PlantArgs& args) {
    args.settings.allow_only({"mode"});
    if (args.settings.get_string("mode", "throw") == "throw") {
      throw std::runtime_error("the model file could not be read");
    }
    declare_state({"x", "1", "", 1.0});
  }
  void derivatives(double, std::span<const double> x, const gs::PlantInputs&,
                   std::span<double> dxdt) const override {
    dxdt[0] = -x[0];
  }
};

}  // namespace

GAINSCHED_EXPORT_PLANT(ThrowingPlant, "throwing", "0.0.1", "a factory that throws")
