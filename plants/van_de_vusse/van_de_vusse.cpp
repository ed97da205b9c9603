// The Van de Vusse reactor, the classic benchmark of nonlinear predictive control: a jacketed CSTR
// making cyclopentenol (B) from cyclopentadiene (A), A -> B -> C with the side reaction 2A -> D.
// The model is the one of Engell and Klatt (1993, "Nonlinear control of a non-minimum-phase
// CSTR", ACC) in the form, with the constants, input bounds and operating point of Chen,
// Kremling and Allgöwer (1995, "Nonlinear predictive control of a benchmark CSTR", ECC'95,
// Rome, pp. 3247-3252); every number below is as Chen et al. 1995 give it. The paper's own text
// was not at hand: the values were read from two public implementations that cite it and agree
// digit for digit (TuneMPC's examples/cstr/cstr_model.py, after Chen's 1997 thesis, and a
// MATLAB script citing the 1995 paper), and the printed steady state below confirms them.
//
// Time is in hours (every rate constant is per hour), concentrations in mol/L, temperatures in
// degrees Celsius as in the paper (the Arrhenius terms add 273.15), heats in kJ:
//
//   k_i(T)  = k_i0 exp(-E_i/R / (T + 273.15))
//   dcA/dt  = F/V (cA0 - cA) - k1 cA - k3 cA^2
//   dcB/dt  = -F/V cB + k1 cA - k2 cB
//   dT/dt   = F/V (Tin - T) - (k1 cA dH_AB + k2 cB dH_BC + k3 cA^2 dH_AD) / (rho Cp)
//             + k_w A_R / (rho Cp V_R) (TK - T)
//   dTK/dt  = (QK + k_w A_R (T - TK)) / (m_K Cp_K)
//
// The inputs are FV = F/V, the dilution rate, and QK, the heat added to the jacket (negative:
// removed); the disturbances are cA0 and Tin, the feed's concentration and temperature.
// k3 cA^2 is the rate at which A is consumed by 2A -> D (D forms at half of it), as the paper
// writes the balance. C and D are not states: nothing else depends on them, and at steady state
// the A atoms close as cA + cB + cC + 2 cD = cA0 with cC = k2 cB / (F/V), cD = k3 cA^2 / (2 F/V).
// The dH are reaction enthalpies (negative: exothermic; A -> B is slightly endothermic).
//
// The operating point of Chen et al. is F/V = 14.19 1/h, QK = -1113.5 kJ/h, cA0 = 5.1 mol/L,
// Tin = 104.9 degC, with the steady state printed as (cA, cB, T, TK) = (2.14, 1.09, 114.2,
// 112.9). Newton on the four balances gives (2.1402105, 1.0903044, 114.191084, 112.906593),
// the default x0 here (dx/dt below 5e-5 there); it rounds to the printed point, which itself is
// off by dTK/dt = 1.34 K/h and dT/dt = -0.56 K/h (T and TK rounded to 0.1 K). At the nominal QK
// the steady cB has an interior maximum in the dilution rate, 1.090650 mol/L at F/V = 14.7434 1/h,
// just above the nominal 14.19: there the steady-state gain dcB/d(F/V) changes sign, which is
// what makes the plant a benchmark (docs/plants.md,
// tests/plants/van_de_vusse/van_de_vusse_test.cpp).

#include <cmath>
#include <cstddef>
#include <span>

#include "gainsched/config.hpp"
#include "gainsched/declaration_order.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plugin.hpp"

namespace gs::plants {
namespace {

constexpr double kCelsiusToKelvin = 273.15;

// k0 exp(-E/R / T_K) and its derivative in T (the same in degC and K). Where k underflows to 0
// (T_K near absolute zero) E/T_K^2 may overflow: the derivative is 0 there, not 0 * inf.
struct Arrhenius {
  double k;
  double dk_dT;
};

Arrhenius arrhenius(double k0, double e_over_r, double temperature_celsius) {
  const double kelvin = temperature_celsius + kCelsiusToKelvin;
  const double k = k0 * std::exp(-e_over_r / kelvin);
  return {k, k > 0.0 ? k * e_over_r / (kelvin * kelvin) : 0.0};
}

class VanDeVusse final : public Plant {
 public:
  enum State : std::size_t { cA, cB, T, TK, kStates };
  enum Input : std::size_t { FV, QK };
  enum Disturbance : std::size_t { cA0, Tin };
  enum Parameter : std::size_t {
    k10,
    k20,
    k30,
    E1_over_R,
    E2_over_R,
    E3_over_R,
    dH_AB,
    dH_BC,
    dH_AD,
    rho,
    Cp,
    Cp_K,
    A_R,
    V_R,
    m_K,
    k_w,
  };

  explicit VanDeVusse(const PlantArgs& args) {
    const DeclarationOrder expect("van_de_vusse");
    args.settings.allow_only({});

    // Only the physical limits: concentrations are not negative, temperatures not below absolute
    // zero. No upper bound follows from the model alone (cA0 is a disturbance).
    constexpr double absolute_zero = -kCelsiusToKelvin;
    expect(declare_state({.name = "cA",
                          .unit = "mol/L",
                          .description = "concentration of A (cyclopentadiene) in the reactor",
                          .initial = 2.1402105,
                          .lower = 0.0}),
           cA);
    expect(declare_state({.name = "cB",
                          .unit = "mol/L",
                          .description = "concentration of B (cyclopentenol, the product)",
                          .initial = 1.0903044,
                          .lower = 0.0}),
           cB);
    expect(declare_state({.name = "T",
                          .unit = "degC",
                          .description = "reactor temperature",
                          .initial = 114.191084,
                          .lower = absolute_zero}),
           T);
    expect(declare_state({.name = "TK",
                          .unit = "degC",
                          .description = "cooling jacket temperature",
                          .initial = 112.906593,
                          .lower = absolute_zero}),
           TK);

    // The input bounds of Chen et al. 1995.
    expect(declare_input({.name = "FV",
                          .unit = "1/h",
                          .description = "dilution rate, feed flow over reactor volume",
                          .lower = 3.0,
                          .upper = 35.0,
                          .nominal = 14.19}),
           FV);
    expect(declare_input({.name = "QK",
                          .unit = "kJ/h",
                          .description = "heat added to the jacket (negative: removed)",
                          .lower = -9000.0,
                          .upper = 0.0,
                          .nominal = -1113.5}),
           QK);

    expect(declare_disturbance({.name = "cA0",
                                .unit = "mol/L",
                                .description = "concentration of A in the feed",
                                .nominal = 5.1}),
           cA0);
    expect(
        declare_disturbance(
            {.name = "Tin", .unit = "degC", .description = "feed temperature", .nominal = 104.9}),
        Tin);

    // Chen et al. 1995.
    expect(declare_parameter({.name = "k10",
                              .unit = "1/h",
                              .description = "pre-exponential factor of A -> B",
                              .default_value = 1.287e12,
                              .lower = 0.0}),
           k10);
    expect(declare_parameter({.name = "k20",
                              .unit = "1/h",
                              .description = "pre-exponential factor of B -> C",
                              .default_value = 1.287e12,
                              .lower = 0.0}),
           k20);
    expect(declare_parameter({.name = "k30",
                              .unit = "L/(mol h)",
                              .description = "pre-exponential factor of 2A -> D",
                              .default_value = 9.043e9,
                              .lower = 0.0}),
           k30);
    expect(declare_parameter({.name = "E1_over_R",
                              .unit = "K",
                              .description = "activation energy over R of A -> B",
                              .default_value = 9758.3,
                              .lower = 0.0}),
           E1_over_R);
    expect(declare_parameter({.name = "E2_over_R",
                              .unit = "K",
                              .description = "activation energy over R of B -> C",
                              .default_value = 9758.3,
                              .lower = 0.0}),
           E2_over_R);
    expect(declare_parameter({.name = "E3_over_R",
                              .unit = "K",
                              .description = "activation energy over R of 2A -> D",
                              .default_value = 8560.0,
                              .lower = 0.0}),
           E3_over_R);
    expect(declare_parameter({.name = "dH_AB",
                              .unit = "kJ/mol",
                              .description = "reaction enthalpy of A -> B, per mol A",
                              .default_value = 4.2}),
           dH_AB);
    expect(declare_parameter({.name = "dH_BC",
                              .unit = "kJ/mol",
                              .description = "reaction enthalpy of B -> C, per mol B",
                              .default_value = -11.0}),
           dH_BC);
    expect(declare_parameter({.name = "dH_AD",
                              .unit = "kJ/mol",
                              .description = "reaction enthalpy of 2A -> D, per mol A",
                              .default_value = -41.85}),
           dH_AD);
    expect(declare_parameter({.name = "rho",
                              .unit = "kg/L",
                              .description = "density of the reactor contents",
                              .default_value = 0.9342,
                              .lower = 0.0}),
           rho);
    expect(declare_parameter({.name = "Cp",
                              .unit = "kJ/(kg K)",
                              .description = "heat capacity of the reactor contents",
                              .default_value = 3.01,
                              .lower = 0.0}),
           Cp);
    expect(declare_parameter({.name = "Cp_K",
                              .unit = "kJ/(kg K)",
                              .description = "heat capacity of the coolant",
                              .default_value = 2.0,
                              .lower = 0.0}),
           Cp_K);
    expect(declare_parameter({.name = "A_R",
                              .unit = "m2",
                              .description = "heat transfer area of the jacket",
                              .default_value = 0.215,
                              .lower = 0.0}),
           A_R);
    expect(declare_parameter({.name = "V_R",
                              .unit = "L",
                              .description = "reactor volume",
                              .default_value = 10.0,
                              .lower = 0.0}),
           V_R);
    expect(declare_parameter({.name = "m_K",
                              .unit = "kg",
                              .description = "mass of coolant in the jacket",
                              .default_value = 5.0,
                              .lower = 0.0}),
           m_K);
    expect(declare_parameter({.name = "k_w",
                              .unit = "kJ/(h m2 K)",
                              .description = "heat transfer coefficient of the jacket wall",
                              .default_value = 4032.0,
                              .lower = 0.0}),
           k_w);
  }

  // Hours: the rate constants of Chen et al. are per hour and its inputs are F/V in 1/h and
  // QK in kJ/h. The reactor's time constants are minutes (1/(F/V + k1) = 2 min at the
  // operating point), the jacket's 42 s (m_K Cp_K / (k_w A_R)): a control interval of about
  // 0.005 h (18 s; TuneMPC's NMPC of it samples every 20 s).
  std::string_view time_unit() const override { return "h"; }

  void derivatives(double, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    const auto& p = held.parameters;
    const double dilution = held.inputs[FV];
    const double k1 = arrhenius(p[k10], p[E1_over_R], x[T]).k;
    const double k2 = arrhenius(p[k20], p[E2_over_R], x[T]).k;
    const double k3 = arrhenius(p[k30], p[E3_over_R], x[T]).k;
    const double r1 = k1 * x[cA];
    const double r2 = k2 * x[cB];
    const double r3 = k3 * x[cA] * x[cA];
    const double rho_cp = p[rho] * p[Cp];
    const double exchange = p[k_w] * p[A_R] * (x[TK] - x[T]);  // kJ/h into the reactor

    dxdt[cA] = dilution * (held.disturbances[cA0] - x[cA]) - r1 - r3;
    dxdt[cB] = -dilution * x[cB] + r1 - r2;
    dxdt[T] = dilution * (held.disturbances[Tin] - x[T]) -
              (r1 * p[dH_AB] + r2 * p[dH_BC] + r3 * p[dH_AD]) / rho_cp +
              exchange / (rho_cp * p[V_R]);
    dxdt[TK] = (held.inputs[QK] - exchange) / (p[m_K] * p[Cp_K]);
  }

  bool has_jacobian() const override { return true; }

  void jacobian(double, std::span<const double> x, const PlantInputs& held,
                std::span<double> j) const override {
    const auto& p = held.parameters;
    const double dilution = held.inputs[FV];
    const Arrhenius a1 = arrhenius(p[k10], p[E1_over_R], x[T]);
    const Arrhenius a2 = arrhenius(p[k20], p[E2_over_R], x[T]);
    const Arrhenius a3 = arrhenius(p[k30], p[E3_over_R], x[T]);
    const double ca = x[cA];
    const double cb = x[cB];
    // The rates' partial derivatives: r1 = k1 cA, r2 = k2 cB, r3 = k3 cA^2.
    const double dr1_dcA = a1.k, dr1_dT = a1.dk_dT * ca;
    const double dr2_dcB = a2.k, dr2_dT = a2.dk_dT * cb;
    const double dr3_dcA = 2.0 * a3.k * ca, dr3_dT = a3.dk_dT * ca * ca;
    const double rho_cp = p[rho] * p[Cp];
    const double wall = p[k_w] * p[A_R];
    const double jacket_capacity = p[m_K] * p[Cp_K];

    const auto at = [j](std::size_t row, std::size_t column) -> double& {
      return j[row + column * kStates];
    };
    for (double& entry : j)
      entry = 0.0;

    at(cA, cA) = -dilution - dr1_dcA - dr3_dcA;
    at(cA, T) = -dr1_dT - dr3_dT;

    at(cB, cA) = dr1_dcA;
    at(cB, cB) = -dilution - dr2_dcB;
    at(cB, T) = dr1_dT - dr2_dT;

    at(T, cA) = -(dr1_dcA * p[dH_AB] + dr3_dcA * p[dH_AD]) / rho_cp;
    at(T, cB) = -dr2_dcB * p[dH_BC] / rho_cp;
    at(T, T) = -dilution - (dr1_dT * p[dH_AB] + dr2_dT * p[dH_BC] + dr3_dT * p[dH_AD]) / rho_cp -
               wall / (rho_cp * p[V_R]);
    at(T, TK) = wall / (rho_cp * p[V_R]);

    at(TK, T) = wall / jacket_capacity;
    at(TK, TK) = -wall / jacket_capacity;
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
    at(cA, FV) = held.disturbances[cA0] - x[cA];
    at(cB, FV) = -x[cB];
    at(T, FV) = held.disturbances[Tin] - x[T];
    at(TK, QK) = 1.0 / (p[m_K] * p[Cp_K]);
  }
};

}  // namespace
}  // namespace gs::plants

GAINSCHED_EXPORT_PLANT(gs::plants::VanDeVusse, "van_de_vusse", "1.0.0",
                       "Van de Vusse reactor A -> B -> C, 2A -> D: cB from the dilution rate and "
                       "the jacket heat")
