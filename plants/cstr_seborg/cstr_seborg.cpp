// The classic exothermic CSTR of Seborg et al. (Process Dynamics and Control, the A -> B reactor
// with a cooling jacket), with its textbook constants. Time is in minutes, volumes in litres,
// concentrations in mol/L:
//
//   rA     = k0 exp(-EA_over_R / T) Ca
//   dCa/dt = q/V (Caf - Ca) - rA
//   dT/dt  = q/V (Ti - T) + (-dH)/(rho C) rA + UA/(rho C V) (Tc - T)
//
// Steady states (found by bisection on T with Ca = Caf / (1 + k(T) V/q), see docs/plants.md):
// at Tc = 300 K there are three, (Ca, T) = (0.8773, 324.48), (0.4999, 350.01) and (0.2088, 369.70).
// The textbook point (0.5, 350) is the middle one, a saddle; the hot one is an unstable focus;
// only the cold one is stable. For every Tc in the input range [295, 302] the cold branch exists
// (Ca from 0.9268 down to 0.8348); it vanishes (the reactor ignites) above Tc = 303.23. The
// default x0 = (0.8, 330) is not a steady state for any Tc: holding Ca at 0.8 would need
// T = 331.61 and Tc = 302.82, above the range. The nominal input is Tc = 300, whose cold steady
// state the plant settles to from x0.

#include <cmath>
#include <cstddef>
#include <span>

#include "gainsched/config.hpp"
#include "gainsched/declaration_order.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plugin.hpp"

namespace gs::plants {
namespace {

class CstrSeborg final : public Plant {
 public:
  enum State : std::size_t { Ca, T, kStates };
  enum Input : std::size_t { Tc };
  enum Disturbance : std::size_t { Ti, Caf };
  enum Parameter : std::size_t { q, V, rho, C, dH, EA_over_R, k0, UA };

  explicit CstrSeborg(const PlantArgs& args) {
    const DeclarationOrder expect("cstr_seborg");
    args.settings.allow_only({});

    expect(declare_state({.name = "Ca",
                          .unit = "mol/L",
                          .description = "concentration of A in the reactor",
                          .initial = 0.8,
                          .lower = 0.0}),
           Ca);
    expect(declare_state({.name = "T",
                          .unit = "K",
                          .description = "reactor temperature",
                          .initial = 330.0,
                          .lower = 0.0}),
           T);

    expect(declare_input({.name = "Tc",
                          .unit = "K",
                          .description = "cooling jacket temperature",
                          .lower = 295.0,
                          .upper = 302.0,
                          .nominal = 300.0}),
           Tc);

    expect(declare_disturbance(
               {.name = "Ti", .unit = "K", .description = "feed temperature", .nominal = 350.0}),
           Ti);
    expect(declare_disturbance({.name = "Caf",
                                .unit = "mol/L",
                                .description = "concentration of A in the feed",
                                .nominal = 1.0}),
           Caf);

    expect(declare_parameter({.name = "q",
                              .unit = "L/min",
                              .description = "feed (and outlet) flow rate",
                              .default_value = 100.0,
                              .lower = 0.0}),
           q);
    expect(declare_parameter({.name = "V",
                              .unit = "L",
                              .description = "reactor volume",
                              .default_value = 100.0,
                              .lower = 0.0}),
           V);
    expect(declare_parameter({.name = "rho",
                              .unit = "g/L",
                              .description = "density of the mixture",
                              .default_value = 1000.0,
                              .lower = 0.0}),
           rho);
    expect(declare_parameter({.name = "C",
                              .unit = "J/(g K)",
                              .description = "heat capacity of the mixture",
                              .default_value = 0.239,
                              .lower = 0.0}),
           C);
    expect(declare_parameter({.name = "dH",
                              .unit = "J/mol",
                              .description = "heat of reaction (negative: exothermic)",
                              .default_value = -5e4}),
           dH);
    expect(declare_parameter({.name = "EA_over_R",
                              .unit = "K",
                              .description = "activation energy over the gas constant",
                              .default_value = 8750.0,
                              .lower = 0.0}),
           EA_over_R);
    expect(declare_parameter({.name = "k0",
                              .unit = "1/min",
                              .description = "pre-exponential factor",
                              .default_value = 7.2e10,
                              .lower = 0.0}),
           k0);
    expect(declare_parameter({.name = "UA",
                              .unit = "J/(min K)",
                              .description = "jacket heat transfer coefficient x area",
                              .default_value = 5e4,
                              .lower = 0.0}),
           UA);
  }

  std::string_view time_unit() const override { return "min"; }

  void derivatives(double, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    const auto& p = held.parameters;
    const double rho_c = p[rho] * p[C];
    const double rate = p[k0] * std::exp(-p[EA_over_R] / x[T]) * x[Ca];
    const double dilution = p[q] / p[V];
    dxdt[Ca] = dilution * (held.disturbances[Caf] - x[Ca]) - rate;
    dxdt[T] = dilution * (held.disturbances[Ti] - x[T]) + (-p[dH]) / rho_c * rate +
              p[UA] / (rho_c * p[V]) * (held.inputs[Tc] - x[T]);
  }

  bool has_jacobian() const override { return true; }

  void jacobian(double, std::span<const double> x, const PlantInputs& held,
                std::span<double> j) const override {
    const auto& p = held.parameters;
    const double rho_c = p[rho] * p[C];
    const double temp = x[T];
    const double k = p[k0] * std::exp(-p[EA_over_R] / temp);
    // d(k0 exp(-E/T) Ca)/dT = k Ca E / T^2.
    const double drate_dT = k * x[Ca] * p[EA_over_R] / (temp * temp);
    const double dilution = p[q] / p[V];
    const double heat = -p[dH] / rho_c;
    const auto at = [j](std::size_t row, std::size_t column) -> double& {
      return j[row + column * kStates];
    };
    at(Ca, Ca) = -dilution - k;
    at(Ca, T) = -drate_dT;
    at(T, Ca) = heat * k;
    at(T, T) = -dilution + heat * drate_dT - p[UA] / (rho_c * p[V]);
  }

  bool has_input_jacobian() const override { return true; }

  void input_jacobian(double, std::span<const double>, const PlantInputs& held,
                      std::span<double> j) const override {
    const auto& p = held.parameters;
    j[Ca] = 0.0;
    j[T] = p[UA] / (p[rho] * p[C] * p[V]);
  }

 private:
};

}  // namespace
}  // namespace gs::plants

GAINSCHED_EXPORT_PLANT(gs::plants::CstrSeborg, "cstr_seborg", "1.0.0",
                       "Seborg's exothermic CSTR A -> B: Ca and T from the jacket temperature")
