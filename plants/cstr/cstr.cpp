// The CSTR of Bloor et al.'s control-informed RL paper: A -> B -> C in a jacketed tank whose
// volume varies with the feed. Equations and constants are those of the authors' code (see
// shared/reference/cirl-cstr/README.md), which differs from the paper's printed equations in two
// typos: the Arrhenius exponent is exp(-E/RT) and dCb/dt gains rA and loses rB.

#include <cmath>
#include <cstddef>
#include <span>

#include "gainsched/config.hpp"
#include "gainsched/declaration_order.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plugin.hpp"

namespace gs::plants {
namespace {

class Cstr final : public Plant {
 public:
  // Indices in declaration order; the constructor checks that declare_* agrees.
  enum State : std::size_t { Ca, Cb, Cc, T, V, kStates };
  enum Input : std::size_t { Tc, Fin };
  enum Disturbance : std::size_t { Caf };
  enum Parameter : std::size_t {
    Tf,
    Fout,
    rho,
    Cp,
    UA,
    mdelH_AB,
    EoverR_AB,
    k0_AB,
    mdelH_BC,
    EoverR_BC,
    k0_BC,
  };

  explicit Cstr(const PlantArgs& args) {
    const DeclarationOrder expect("cstr");
    args.settings.allow_only({});

    expect(declare_state({"Ca", "mol/m3", "concentration of A", 0.8, 0.0}), Ca);
    expect(declare_state({"Cb", "mol/m3", "concentration of B (the product)", 0.0, 0.0}), Cb);
    expect(declare_state({"Cc", "mol/m3", "concentration of C (the by-product)", 0.0, 0.0}), Cc);
    expect(declare_state({"T", "K", "reactor temperature", 327.0}), T);
    expect(declare_state({"V", "m3", "reactor volume", 102.0, 0.0}), V);

    expect(declare_input({"Tc", "K", "cooling jacket temperature", 290.0, 450.0, 302.0}), Tc);
    expect(declare_input({"Fin", "m3/min", "feed flow rate", 99.0, 105.0, 100.0}), Fin);

    expect(declare_disturbance({"Caf", "mol/m3", "concentration of A in the feed", 1.0}), Caf);

    expect(declare_parameter({"Tf", "K", "feed temperature", 350.0, 0.0}), Tf);
    expect(declare_parameter({"Fout", "m3/min", "outlet flow rate", 100.0, 0.0}), Fout);
    expect(declare_parameter({"rho", "kg/m3", "density of the reacting mixture", 1000.0, 0.0}),
           rho);
    expect(declare_parameter({"Cp", "J/(kg K)", "heat capacity of the mixture", 0.239, 0.0}), Cp);
    expect(
        declare_parameter({"UA", "J/(min K)", "jacket heat transfer coefficient x area", 5e4, 0.0}),
        UA);
    expect(declare_parameter({"mdelH_AB", "J/mol", "heat released by A -> B (minus dH)", 5e3}),
           mdelH_AB);
    expect(declare_parameter({"EoverR_AB", "K", "activation energy over R of A -> B", 8750.0, 0.0}),
           EoverR_AB);
    expect(declare_parameter({"k0_AB", "1/min", "pre-exponential factor of A -> B", 7.2e10, 0.0}),
           k0_AB);
    expect(declare_parameter({"mdelH_BC", "J/mol", "heat released by B -> C (minus dH)", 4e3}),
           mdelH_BC);
    expect(
        declare_parameter({"EoverR_BC", "K", "activation energy over R of B -> C", 10750.0, 0.0}),
        EoverR_BC);
    expect(declare_parameter({"k0_BC", "1/min", "pre-exponential factor of B -> C", 8.2e10, 0.0}),
           k0_BC);
  }

  // Minutes: k0 = 7.2e10 1/min, E/R = 8750 K and UA = 5e4 J/(min K) are Seborg et al.'s
  // textbook CSTR constants, whose time unit is the minute (shared/reference/cirl-cstr leaves it
  // unnamed, "time units").
  std::string_view time_unit() const override { return "min"; }

  void derivatives(double, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    const auto& p = held.parameters;
    const double fin = held.inputs[Fin];
    const double v = x[V];
    const double rate_ab = p[k0_AB] * std::exp(-p[EoverR_AB] / x[T]) * x[Ca];
    const double rate_bc = p[k0_BC] * std::exp(-p[EoverR_BC] / x[T]) * x[Cb];
    const double rho_cp = p[rho] * p[Cp];

    dxdt[Ca] = (fin * held.disturbances[Caf] - p[Fout] * x[Ca]) / v - rate_ab;
    dxdt[Cb] = rate_ab - rate_bc - p[Fout] * x[Cb] / v;
    dxdt[Cc] = rate_bc - p[Fout] * x[Cc] / v;
    dxdt[T] = fin / v * (p[Tf] - x[T]) + p[mdelH_AB] / rho_cp * rate_ab +
              p[mdelH_BC] / rho_cp * rate_bc + p[UA] / (v * rho_cp) * (held.inputs[Tc] - x[T]);
    dxdt[V] = fin - p[Fout];
  }

  bool has_jacobian() const override { return true; }

  void jacobian(double, std::span<const double> x, const PlantInputs& held,
                std::span<double> j) const override {
    const auto& p = held.parameters;
    const double fin = held.inputs[Fin];
    const double caf = held.disturbances[Caf];
    const double v = x[V];
    const double temp = x[T];
    const double k_ab = p[k0_AB] * std::exp(-p[EoverR_AB] / temp);
    const double k_bc = p[k0_BC] * std::exp(-p[EoverR_BC] / temp);
    // d(rate)/dT of an Arrhenius rate k0 exp(-E/T) c is rate * E / T^2.
    const double drate_ab_dt = k_ab * x[Ca] * p[EoverR_AB] / (temp * temp);
    const double drate_bc_dt = k_bc * x[Cb] * p[EoverR_BC] / (temp * temp);
    const double rho_cp = p[rho] * p[Cp];
    const double heat_ab = p[mdelH_AB] / rho_cp;
    const double heat_bc = p[mdelH_BC] / rho_cp;
    const double jacket = p[UA] / (v * rho_cp);
    const double dilution = p[Fout] / v;

    // Column-major: entry (row i, column k) is d(dx_i/dt)/dx_k.
    const auto at = [j](std::size_t row, std::size_t column) -> double& {
      return j[row + column * kStates];
    };
    for (double& entry : j)
      entry = 0.0;

    at(Ca, Ca) = -dilution - k_ab;
    at(Ca, T) = -drate_ab_dt;
    at(Ca, V) = -(fin * caf - p[Fout] * x[Ca]) / (v * v);

    at(Cb, Ca) = k_ab;
    at(Cb, Cb) = -k_bc - dilution;
    at(Cb, T) = drate_ab_dt - drate_bc_dt;
    at(Cb, V) = p[Fout] * x[Cb] / (v * v);

    at(Cc, Cb) = k_bc;
    at(Cc, Cc) = -dilution;
    at(Cc, T) = drate_bc_dt;
    at(Cc, V) = p[Fout] * x[Cc] / (v * v);

    at(T, Ca) = heat_ab * k_ab;
    at(T, Cb) = heat_bc * k_bc;
    at(T, T) = -fin / v + heat_ab * drate_ab_dt + heat_bc * drate_bc_dt - jacket;
    at(T, V) = -fin * (p[Tf] - temp) / (v * v) - jacket * (held.inputs[Tc] - temp) / v;
    // dV/dt = Fin - Fout does not depend on the state: its row stays zero.
  }

  bool has_input_jacobian() const override { return true; }

  void input_jacobian(double, std::span<const double> x, const PlantInputs& held,
                      std::span<double> j) const override {
    const auto& p = held.parameters;
    const double v = x[V];
    const double rho_cp = p[rho] * p[Cp];
    const auto at = [j](std::size_t row, std::size_t column) -> double& {
      return j[row + column * kStates];
    };
    for (double& entry : j)
      entry = 0.0;
    at(T, Tc) = p[UA] / (v * rho_cp);
    at(Ca, Fin) = held.disturbances[Caf] / v;
    at(T, Fin) = (p[Tf] - x[T]) / v;
    at(V, Fin) = 1.0;
  }

 private:
};

}  // namespace
}  // namespace gs::plants

GAINSCHED_EXPORT_PLANT(gs::plants::Cstr, "cstr", "1.0.0",
                       "Bloor et al.'s CSTR: A -> B -> C with cooling jacket")
