// A well-mixed heated tank, written outside the gainsched tree as an example plant plugin.
//
// Liquid flows in at F [m3/min] and temperature Ti [K], is heated by an immersed heater of power
// Q [kW] and drains by gravity through an outlet valve, F_out = c_v * sqrt(h). Time is in minutes.
//
//   dh/dt = (F - c_v sqrt(h)) / A
//   dT/dt = F (Ti - T) / (A h) + 60 Q / (rho_cp A h)          (60 kJ/min per kW)
//
// The energy balance divides by the hold-up A h; below `min_level` the hold-up is taken as
// A * min_level, so an (unphysical) empty tank does not make the right-hand side blow up.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>

#include "gainsched/config.hpp"
#include "gainsched/plugin.hpp"

namespace {

class HeatedTank final : public gs::Plant {
 public:
  explicit HeatedTank(const gs::PlantArgs& args) {
    // This plant has no plugin-specific settings: refuse any, so a typo in `plant.settings`
    // is reported instead of ignored.
    args.settings.allow_only({});
    // States, in the order of the state vector.
    temperature_ = declare_state({.name = "T",
                                  .unit = "K",
                                  .description = "liquid (and outlet) temperature",
                                  .initial = 295.15,
                                  .lower = 250.0,
                                  .upper = 373.15});
    level_ = declare_state({.name = "h",
                            .unit = "m",
                            .description = "liquid level",
                            .initial = 1.0,
                            .lower = 0.0,
                            .upper = 5.0});
    // Manipulated inputs, in the order of the input vector.
    heater_ = declare_input({.name = "Q",
                             .unit = "kW",
                             .description = "heater power",
                             .lower = 0.0,
                             .upper = 50.0,
                             .nominal = 27.9});
    inflow_ = declare_input({.name = "F",
                             .unit = "m3/min",
                             .description = "inlet volumetric flow",
                             .lower = 0.1,
                             .upper = 2.0,
                             .nominal = 0.2});
    inlet_temperature_ = declare_disturbance(
        {.name = "Ti", .unit = "K", .description = "inlet temperature", .nominal = 293.15});
    // Parameters, overridable from an experiment file (plant.parameters).
    area_ = declare_parameter(
        {.name = "area", .unit = "m2", .description = "tank cross-section", .default_value = 1.0});
    outlet_ = declare_parameter({.name = "outlet_coefficient",
                                 .unit = "m2.5/min",
                                 .description = "outlet valve: F_out = c_v sqrt(h)",
                                 .default_value = 0.2});
    rho_cp_ = declare_parameter({.name = "rho_cp",
                                 .unit = "kJ/(m3 K)",
                                 .description = "volumetric heat capacity (water: 4184)",
                                 .default_value = 4184.0});
    min_level_ = declare_parameter({.name = "min_level",
                                    .unit = "m",
                                    .description = "smallest level used for the hold-up",
                                    .default_value = 0.01});
  }

  std::string_view time_unit() const override { return "min"; }

  void derivatives(double /*t*/, std::span<const double> x, const gs::PlantInputs& held,
                   std::span<double> dxdt) const override {
    const Terms v = terms(x, held);
    dxdt[temperature_] = v.dTdt;
    dxdt[level_] = (v.F - v.outflow) / v.area;
  }

  bool has_jacobian() const override { return true; }

  void jacobian(double /*t*/, std::span<const double> x, const gs::PlantInputs& held,
                std::span<double> dfdx) const override {
    const Terms v = terms(x, held);
    const std::size_t n = state_count();
    auto at = [&](std::size_t row, std::size_t col) -> double& { return dfdx[col * n + row]; };
    at(temperature_, temperature_) = -v.F / v.holdup;
    // d(dT/dt)/dh = -(dT/dt) / h while h is above min_level; the hold-up is constant below.
    at(temperature_, level_) = v.level_clamped ? 0.0 : -v.dTdt / v.h;
    at(level_, temperature_) = 0.0;
    // d(c_v sqrt(h))/dh = c_v / (2 sqrt(h)), evaluated no lower than min_level (sqrt is not
    // differentiable at 0).
    at(level_, level_) = -v.cv / (2.0 * std::sqrt(std::max(v.h, v.min_level))) / v.area;
  }

  bool has_input_jacobian() const override { return true; }

  // df/du, the columns in input order (Q, F): what linearisation and MPC use.
  void input_jacobian(double /*t*/, std::span<const double> x, const gs::PlantInputs& held,
                      std::span<double> dfdu) const override {
    const Terms v = terms(x, held);
    const std::size_t n = state_count();
    auto at = [&](std::size_t row, std::size_t col) -> double& { return dfdu[col * n + row]; };
    at(temperature_, heater_) = kJ_per_min_per_kW / (v.rho_cp * v.holdup);
    at(level_, heater_) = 0.0;
    at(temperature_, inflow_) = (v.Ti - v.T) / v.holdup;
    at(level_, inflow_) = 1.0 / v.area;
  }

 private:
  static constexpr double kJ_per_min_per_kW = 60.0;

  struct Terms {
    double T, Ti, h, F, area, cv, rho_cp, min_level, holdup, outflow, dTdt;
    bool level_clamped;
  };

  Terms terms(std::span<const double> x, const gs::PlantInputs& held) const {
    Terms v{};
    v.T = x[temperature_];
    v.h = x[level_];
    const double Q = held.inputs[heater_];
    v.F = held.inputs[inflow_];
    v.Ti = held.disturbances[inlet_temperature_];
    v.area = held.parameters[area_];
    v.cv = held.parameters[outlet_];
    v.rho_cp = held.parameters[rho_cp_];
    v.min_level = held.parameters[min_level_];

    v.level_clamped = v.h < v.min_level;
    v.holdup = v.area * std::max(v.h, v.min_level);    // m3
    v.outflow = v.cv * std::sqrt(std::max(v.h, 0.0));  // m3/min
    v.dTdt =
        v.F * (v.Ti - v.T) / v.holdup + kJ_per_min_per_kW * Q / (v.rho_cp * v.holdup);  // K/min
    return v;
  }

  std::size_t temperature_ = 0, level_ = 0;
  std::size_t heater_ = 0, inflow_ = 0;
  std::size_t inlet_temperature_ = 0;
  std::size_t area_ = 0, outlet_ = 0, rho_cp_ = 0, min_level_ = 0;
};

}  // namespace

GAINSCHED_EXPORT_PLANT(HeatedTank, "heated_tank", "1.0.0",
                       "well-mixed heated tank: temperature and level from heater power and inflow")
