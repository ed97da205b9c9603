// A first-order lag, the simplest plant a controller can be tested on:
//
//   dx/dt = (K (u + d) - x) / tau
//
// with gain K and time constant tau (parameters) and a load disturbance d added to the input
// (nominal 0, so by default dx/dt = (K u - x) / tau). Units are generic: x and u are in "units",
// t and tau in seconds (the plant's time_unit()).
//
// A dead time of N control steps is not part of this plant: a plant holds no simulation state and
// sees only the inputs held over one interval. The loop supplies it (`loop.input_delay: {u: N}`,
// see docs/experiment-files.md), so the same plant with a delay is a first order plus dead time.

#include <cstddef>
#include <span>

#include "gainsched/config.hpp"
#include "gainsched/declaration_order.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plugin.hpp"

namespace gs::plants {
namespace {

class FirstOrder final : public Plant {
 public:
  enum State : std::size_t { x };
  enum Input : std::size_t { u };
  enum Disturbance : std::size_t { d };
  enum Parameter : std::size_t { K, tau };

  explicit FirstOrder(const PlantArgs& args) {
    const DeclarationOrder expect("first_order");
    args.settings.allow_only({});
    // A generic lag has no physical range: the state is unbounded.
    expect(declare_state(
               {.name = "x", .unit = "1", .description = "output of the lag", .initial = 0.0}),
           x);
    expect(declare_input({.name = "u",
                          .unit = "1",
                          .description = "input of the lag",
                          .lower = -10.0,
                          .upper = 10.0,
                          .nominal = 0.0}),
           u);
    expect(declare_disturbance({.name = "d",
                                .unit = "1",
                                .description = "load disturbance, added to the input",
                                .nominal = 0.0}),
           d);
    expect(
        declare_parameter(
            {.name = "K", .unit = "1", .description = "steady-state gain", .default_value = 1.0}),
        K);
    expect(declare_parameter({.name = "tau",
                              .unit = "s",
                              .description = "time constant (< 0: an unstable lag)",
                              .default_value = 0.5}),
           tau);
  }

  // The lag is dimensionless: any unit works as long as tau and dt share it; seconds it is.
  std::string_view time_unit() const override { return "s"; }

  void derivatives(double, std::span<const double> state, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    const auto& p = held.parameters;
    dxdt[x] = (p[K] * (held.inputs[u] + held.disturbances[d]) - state[x]) / p[tau];
  }

  bool has_jacobian() const override { return true; }

  void jacobian(double, std::span<const double>, const PlantInputs& held,
                std::span<double> j) const override {
    j[0] = -1.0 / held.parameters[tau];
  }

  bool has_input_jacobian() const override { return true; }

  void input_jacobian(double, std::span<const double>, const PlantInputs& held,
                      std::span<double> j) const override {
    j[0] = held.parameters[K] / held.parameters[tau];
  }

 private:
};

}  // namespace
}  // namespace gs::plants

GAINSCHED_EXPORT_PLANT(gs::plants::FirstOrder, "first_order", "1.0.0",
                       "first-order lag dx/dt = (K (u + d) - x) / tau")
