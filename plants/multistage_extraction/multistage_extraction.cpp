// A five-stage counter-current extraction (gas-liquid) column, as in pc-gym's multistage
// extraction model. Liquid flows down through stages 1..5 at L, carrying solute X; gas flows up
// through stages 5..1 at G, carrying solute Y. Stage i transfers, from liquid to gas,
//
//   Q_i    = Kla (X_i - y*(Y_i)) Vl,     y*(Y) = max(Y, 0)^eq_exponent / m
//   dX_i/dt = (L (X_{i-1} - X_i) - Q_i) / Vl
//   dY_i/dt = (G (Y_{i+1} - Y_i) + Q_i) / Vg
//
// with X_0 = X0 (liquid feed) and Y_6 = Y6 (gas feed) as disturbances. At equilibrium,
// Y^eq_exponent = m X, nothing is transferred. Concentrations are normalised (dimensionless, which
// is what makes the power law Y^2 = m X consistent); time is in hours, flows in m3/h, volumes in
// m3.
//
// Why max(Y, 0): the equilibrium term Y^eq_exponent is even in Y for the default exponent 2, so a
// slightly negative Y (an integrator overshooting near zero) would look like a positive one, make
// Q negative and drive Y further down: a spurious runaway. Clipping at zero makes the equilibrium
// term of a gas free of solute zero, so Q >= 0 there and Y is pushed back up; it is continuous,
// and for eq_exponent > 1 so is its derivative. eq_exponent must be > 0. In the Jacobian,
// dy*/dY = eq_exponent max(Y, 0)^(eq_exponent - 1) / m for Y > 0 and 0 for Y <= 0.
//
// The state vector interleaves the stages: X1, Y1, X2, Y2, ..., X5, Y5. The nominal inputs
// (L, G) = (120, 150) m3/h have the steady state X5 = 0.2566, Y1 = 0.3247 (docs/plants.md), near
// the default x0's X5 = 0.25 and Y1 = 0.3.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>

#include "gainsched/config.hpp"
#include "gainsched/declaration_order.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plugin.hpp"

namespace gs::plants {
namespace {

constexpr std::size_t kStages = 5;
constexpr std::size_t kStates = 2 * kStages;
constexpr std::size_t liquid(std::size_t stage) {
  return 2 * stage;
}  // X_{stage+1}
constexpr std::size_t gas(std::size_t stage) {
  return 2 * stage + 1;
}  // Y_{stage+1}

class MultistageExtraction final : public Plant {
 public:
  enum Input : std::size_t { L, G };
  enum Disturbance : std::size_t { X0, Y6 };
  enum Parameter : std::size_t { Vl, Vg, m, Kla, eq_exponent };

  explicit MultistageExtraction(const PlantArgs& args) {
    const DeclarationOrder expect("multistage_extraction");
    args.settings.allow_only({});

    const double initial[kStates] = {0.55, 0.3, 0.45, 0.25, 0.4, 0.2, 0.35, 0.15, 0.25, 0.1};
    for (std::size_t stage = 0; stage < kStages; ++stage) {
      const std::string number = std::to_string(stage + 1);
      expect(declare_state({.name = "X" + number,
                            .unit = "1",
                            .description = "solute concentration of the liquid in stage " + number,
                            .initial = initial[liquid(stage)],
                            .lower = 0.0}),
             liquid(stage));
      expect(declare_state({.name = "Y" + number,
                            .unit = "1",
                            .description = "solute concentration of the gas in stage " + number,
                            .initial = initial[gas(stage)],
                            .lower = 0.0}),
             gas(stage));
    }
    expect(declare_input({.name = "L",
                          .unit = "m3/h",
                          .description = "liquid flow rate",
                          .lower = 5.0,
                          .upper = 500.0,
                          .nominal = 120.0}),
           L);
    expect(declare_input({.name = "G",
                          .unit = "m3/h",
                          .description = "gas flow rate",
                          .lower = 10.0,
                          .upper = 1000.0,
                          .nominal = 150.0}),
           G);
    expect(declare_disturbance({.name = "X0",
                                .unit = "1",
                                .description = "solute concentration of the liquid feed (stage 1)",
                                .nominal = 0.6}),
           X0);
    expect(declare_disturbance({.name = "Y6",
                                .unit = "1",
                                .description = "solute concentration of the gas feed (stage 5)",
                                .nominal = 0.05}),
           Y6);
    expect(declare_parameter({.name = "Vl",
                              .unit = "m3",
                              .description = "liquid hold-up of a stage",
                              .default_value = 5.0,
                              .lower = 0.0}),
           Vl);
    expect(declare_parameter({.name = "Vg",
                              .unit = "m3",
                              .description = "gas hold-up of a stage",
                              .default_value = 5.0,
                              .lower = 0.0}),
           Vg);
    expect(declare_parameter({.name = "m",
                              .unit = "1",
                              .description = "equilibrium constant: Y^eq_exponent = m X",
                              .default_value = 1.0,
                              .lower = 0.0}),
           m);
    expect(declare_parameter({.name = "Kla",
                              .unit = "1/h",
                              .description = "mass transfer coefficient x specific area",
                              .default_value = 5.0,
                              .lower = 0.0}),
           Kla);
    expect(declare_parameter({.name = "eq_exponent",
                              .unit = "1",
                              .description = "exponent of the equilibrium relation (> 0)",
                              .default_value = 2.0,
                              .lower = 0.0}),
           eq_exponent);
  }

  std::string_view time_unit() const override { return "h"; }

  void derivatives(double, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    const auto& p = held.parameters;
    const double flow_l = held.inputs[L];
    const double flow_g = held.inputs[G];
    for (std::size_t stage = 0; stage < kStages; ++stage) {
      const double x_in = stage == 0 ? held.disturbances[X0] : x[liquid(stage - 1)];
      const double y_in = stage + 1 == kStages ? held.disturbances[Y6] : x[gas(stage + 1)];
      const double transfer =
          p[Kla] *
          (x[liquid(stage)] - std::pow(std::max(x[gas(stage)], 0.0), p[eq_exponent]) / p[m]) *
          p[Vl];
      dxdt[liquid(stage)] = (flow_l * (x_in - x[liquid(stage)]) - transfer) / p[Vl];
      dxdt[gas(stage)] = (flow_g * (y_in - x[gas(stage)]) + transfer) / p[Vg];
    }
  }

  bool has_jacobian() const override { return true; }

  void jacobian(double, std::span<const double> x, const PlantInputs& held,
                std::span<double> j) const override {
    const auto& p = held.parameters;
    const double flow_l = held.inputs[L];
    const double flow_g = held.inputs[G];
    const auto at = [j](std::size_t row, std::size_t column) -> double& {
      return j[row + column * kStates];
    };
    for (double& entry : j)
      entry = 0.0;
    for (std::size_t stage = 0; stage < kStages; ++stage) {
      const double y = x[gas(stage)];
      const double dequilibrium =
          y > 0.0 ? p[eq_exponent] * std::pow(y, p[eq_exponent] - 1.0) / p[m] : 0.0;
      const double dq_dx = p[Kla] * p[Vl];
      const double dq_dy = -p[Kla] * dequilibrium * p[Vl];
      const std::size_t xi = liquid(stage);
      const std::size_t yi = gas(stage);
      at(xi, xi) = (-flow_l - dq_dx) / p[Vl];
      at(xi, yi) = -dq_dy / p[Vl];
      if (stage > 0)
        at(xi, liquid(stage - 1)) = flow_l / p[Vl];
      at(yi, yi) = (-flow_g + dq_dy) / p[Vg];
      at(yi, xi) = dq_dx / p[Vg];
      if (stage + 1 < kStages)
        at(yi, gas(stage + 1)) = flow_g / p[Vg];
    }
  }

  bool has_input_jacobian() const override { return true; }

  void input_jacobian(double, std::span<const double> x, const PlantInputs& held,
                      std::span<double> j) const override {
    const auto& p = held.parameters;
    const auto at = [j](std::size_t row, std::size_t column) -> double& {
      return j[row + column * kStates];
    };
    for (double& entry : j)
      entry = 0.0;
    for (std::size_t stage = 0; stage < kStages; ++stage) {
      const double x_in = stage == 0 ? held.disturbances[X0] : x[liquid(stage - 1)];
      const double y_in = stage + 1 == kStages ? held.disturbances[Y6] : x[gas(stage + 1)];
      at(liquid(stage), L) = (x_in - x[liquid(stage)]) / p[Vl];
      at(gas(stage), G) = (y_in - x[gas(stage)]) / p[Vg];
    }
  }

 private:
};

}  // namespace
}  // namespace gs::plants

GAINSCHED_EXPORT_PLANT(gs::plants::MultistageExtraction, "multistage_extraction", "1.0.0",
                       "five-stage counter-current extraction column: X1..X5, Y1..Y5 from L and G")
