// Johansson's quadruple tank. Pump i (voltage v_i, flow k_i v_i) splits its flow by valve gamma_i
// between a lower tank and the upper tank on the other side; upper tanks 3 and 4 drain into lower
// tanks 1 and 2, which drain out. Each outlet follows Torricelli, q = a sqrt(2 g h). Time is in
// seconds, levels in metres:
//
//   dh1/dt = (-a1 s(h1) + a3 s(h3) + gamma1 k1 v1) / A1
//   dh2/dt = (-a2 s(h2) + a4 s(h4) + gamma2 k2 v2) / A2
//   dh3/dt = (-a3 s(h3) + (1 - gamma2) k2 v2) / A3
//   dh4/dt = (-a4 s(h4) + (1 - gamma1) k1 v1) / A4
//
// with s(h) = sqrt(2 g max(h, 0)): an empty tank has no outflow. The right-hand side stays finite
// for any level, and because every pump voltage is at least 0.1 V each tank has a positive inflow,
// so a level that reaches 0 rises again instead of being drained below it.
//
// The Jacobian: d s(h)/dh = g / s(h) for h > 0, which grows without bound as h -> 0+. For h <= 0
// it is the left derivative, 0 (the outflow of an empty tank does not change with the level).
// Exactly at 0 the two one-sided derivatives are 0 and +infinity; jacobian() returns 0 there too.
//
// With gamma1 + gamma2 < 1 (the defaults, 0.2 + 0.2) most of pump 1's flow reaches tank 2 and
// most of pump 2's reaches tank 1: the plant is non-minimum phase, its steady-state RGA for the
// pairing h1 <- v1, h2 <- v2 is gamma1 gamma2 / (gamma1 + gamma2 - 1) = -1/15, and the sensible
// decentralised pairing is h1 <- v2, h2 <- v1 (see docs/plants.md).
//
// The default x0 = (0.141, 0.112, 0.072, 0.42) is not a steady state. The nominal inputs
// (v1, v2) = (4.7, 6.6) V hold h1 and h2 near x0's values: their steady state is
// (0.14069, 0.11214, 0.32059, 0.08330) m.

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

class FourTank final : public Plant {
 public:
  enum State : std::size_t { h1, h2, h3, h4, kStates };
  enum Input : std::size_t { v1, v2 };
  enum Parameter : std::size_t { g, gamma1, gamma2, k1, k2, a1, a2, a3, a4, A1, A2, A3, A4 };

  explicit FourTank(const PlantArgs& args) {
    const DeclarationOrder expect("four_tank");
    args.settings.allow_only({});

    const double initial[] = {0.141, 0.112, 0.072, 0.42};
    const char* const names[] = {"h1", "h2", "h3", "h4"};
    const char* const descriptions[] = {
        "level of tank 1 (lower left)", "level of tank 2 (lower right)",
        "level of tank 3 (upper left)", "level of tank 4 (upper right)"};
    for (std::size_t i = 0; i < kStates; ++i) {
      // No tank height is modelled (no overflow): a level has no upper bound.
      expect(declare_state({.name = names[i],
                            .unit = "m",
                            .description = descriptions[i],
                            .initial = initial[i],
                            .lower = 0.0}),
             i);
    }
    expect(declare_input({.name = "v1",
                          .unit = "V",
                          .description = "voltage of pump 1 (feeds tanks 1 and 4)",
                          .lower = 0.1,
                          .upper = 10.0,
                          .nominal = 4.7}),
           v1);
    expect(declare_input({.name = "v2",
                          .unit = "V",
                          .description = "voltage of pump 2 (feeds tanks 2 and 3)",
                          .lower = 0.1,
                          .upper = 10.0,
                          .nominal = 6.6}),
           v2);

    expect(declare_parameter({.name = "g",
                              .unit = "m/s2",
                              .description = "gravitational acceleration",
                              .default_value = 9.81,
                              .lower = 0.0}),
           g);
    expect(declare_parameter({.name = "gamma1",
                              .unit = "1",
                              .description = "fraction of pump 1's flow to tank 1 (rest: tank 4)",
                              .default_value = 0.2,
                              .lower = 0.0,
                              .upper = 1.0}),
           gamma1);
    expect(declare_parameter({.name = "gamma2",
                              .unit = "1",
                              .description = "fraction of pump 2's flow to tank 2 (rest: tank 3)",
                              .default_value = 0.2,
                              .lower = 0.0,
                              .upper = 1.0}),
           gamma2);
    expect(declare_parameter({.name = "k1",
                              .unit = "m3/(s V)",
                              .description = "flow of pump 1 per volt",
                              .default_value = 0.00085,
                              .lower = 0.0}),
           k1);
    expect(declare_parameter({.name = "k2",
                              .unit = "m3/(s V)",
                              .description = "flow of pump 2 per volt",
                              .default_value = 0.00095,
                              .lower = 0.0}),
           k2);
    const double outlet[] = {0.0035, 0.0030, 0.0020, 0.0025};
    const char* const outlet_names[] = {"a1", "a2", "a3", "a4"};
    const char* const area_names[] = {"A1", "A2", "A3", "A4"};
    for (std::size_t i = 0; i < kStates; ++i) {
      expect(declare_parameter({.name = outlet_names[i],
                                .unit = "m2",
                                .description = std::string("outlet area of tank ") + names[i],
                                .default_value = outlet[i],
                                .lower = 0.0}),
             a1 + i);
    }
    for (std::size_t i = 0; i < kStates; ++i) {
      expect(declare_parameter({.name = area_names[i],
                                .unit = "m2",
                                .description = std::string("cross-section of tank ") + names[i],
                                .default_value = 1.0,
                                .lower = 0.0}),
             A1 + i);
    }
  }

  std::string_view time_unit() const override { return "s"; }

  void derivatives(double, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    const auto& p = held.parameters;
    double out[kStates];
    for (std::size_t i = 0; i < kStates; ++i)
      out[i] = p[a1 + i] * std::sqrt(2.0 * p[g] * std::max(x[i], 0.0));
    const double pump1 = p[k1] * held.inputs[v1];
    const double pump2 = p[k2] * held.inputs[v2];
    dxdt[h1] = (-out[h1] + out[h3] + p[gamma1] * pump1) / p[A1];
    dxdt[h2] = (-out[h2] + out[h4] + p[gamma2] * pump2) / p[A2];
    dxdt[h3] = (-out[h3] + (1.0 - p[gamma2]) * pump2) / p[A3];
    dxdt[h4] = (-out[h4] + (1.0 - p[gamma1]) * pump1) / p[A4];
  }

  bool has_jacobian() const override { return true; }

  void jacobian(double, std::span<const double> x, const PlantInputs& held,
                std::span<double> j) const override {
    const auto& p = held.parameters;
    // d(a sqrt(2 g h))/dh = a g / sqrt(2 g h) for h > 0; 0 for an empty tank (see the header).
    double slope[kStates];
    for (std::size_t i = 0; i < kStates; ++i)
      slope[i] = x[i] > 0.0 ? p[a1 + i] * p[g] / std::sqrt(2.0 * p[g] * x[i]) : 0.0;
    const auto at = [j](std::size_t row, std::size_t column) -> double& {
      return j[row + column * kStates];
    };
    for (double& entry : j)
      entry = 0.0;
    at(h1, h1) = -slope[h1] / p[A1];
    at(h1, h3) = slope[h3] / p[A1];
    at(h2, h2) = -slope[h2] / p[A2];
    at(h2, h4) = slope[h4] / p[A2];
    at(h3, h3) = -slope[h3] / p[A3];
    at(h4, h4) = -slope[h4] / p[A4];
  }

  bool has_input_jacobian() const override { return true; }

  void input_jacobian(double, std::span<const double>, const PlantInputs& held,
                      std::span<double> j) const override {
    const auto& p = held.parameters;
    const auto at = [j](std::size_t row, std::size_t column) -> double& {
      return j[row + column * kStates];
    };
    for (double& entry : j)
      entry = 0.0;
    at(h1, v1) = p[gamma1] * p[k1] / p[A1];
    at(h4, v1) = (1.0 - p[gamma1]) * p[k1] / p[A4];
    at(h2, v2) = p[gamma2] * p[k2] / p[A2];
    at(h3, v2) = (1.0 - p[gamma2]) * p[k2] / p[A3];
  }

 private:
};

}  // namespace
}  // namespace gs::plants

GAINSCHED_EXPORT_PLANT(gs::plants::FourTank, "four_tank", "1.0.0",
                       "Johansson's quadruple tank: four levels from two pump voltages")
