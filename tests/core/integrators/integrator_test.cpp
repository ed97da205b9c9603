// One suite every integration method must pass, on plants whose exact behaviour is known.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/plant.hpp"

// Counts operator new calls while armed, to check that advance() does not allocate.
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

// GCC pairs the malloc inside operator new with the free inside operator delete and warns about
// a mismatch that is, here, exactly the point.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed))
    ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size))
    return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop

namespace {

using gs::IntegrationMethod;

// dx_i/dt = -k_i x_i + u_i: x_i(t) = u_i/k_i + (x_i(0) - u_i/k_i) exp(-k_i t).
class LinearDecay final : public gs::Plant {
 public:
  std::string_view time_unit() const override { return "s"; }
  LinearDecay() {
    declare_state({"fast", "", "", 1.0});
    declare_state({"slow", "", "", -2.0});
    declare_input({"u_fast", "", "", -10, 10, 0.5});
    declare_input({"u_slow", "", "", -10, 10, 1.0});
    declare_parameter({"k_fast", "1/s", "", 10.0});
    declare_parameter({"k_slow", "1/s", "", 0.5});
  }
  void derivatives(double, std::span<const double> x, const gs::PlantInputs& held,
                   std::span<double> dxdt) const override {
    for (std::size_t i = 0; i < 2; ++i)
      dxdt[i] = -held.parameters[i] * x[i] + held.inputs[i];
  }
  bool has_jacobian() const override { return true; }
  void jacobian(double, std::span<const double>, const gs::PlantInputs& held,
                std::span<double> j) const override {
    j[0] = -held.parameters[0];
    j[1] = 0.0;
    j[2] = 0.0;
    j[3] = -held.parameters[1];
  }
  static double exact(double x0, double k, double u, double t) {
    return u / k + (x0 - u / k) * std::exp(-k * t);
  }
};

// q' = p, p' = -w^2 q; no Jacobian, so CVODE BDF uses difference quotients.
class Oscillator final : public gs::Plant {
 public:
  std::string_view time_unit() const override { return "s"; }
  Oscillator() {
    declare_state({"q", "m", "", 1.0});
    declare_state({"p", "m/s", "", 0.0});
    declare_parameter({"w", "rad/s", "", 2.0});
  }
  void derivatives(double, std::span<const double> x, const gs::PlantInputs& held,
                   std::span<double> dxdt) const override {
    const double w = held.parameters[0];
    dxdt[0] = x[1];
    dxdt[1] = -w * w * x[0];
  }
};

// dx/dt = 1 until x passes 1.5, then NaN: a model evaluated outside its domain.
class GoesNaN final : public gs::Plant {
 public:
  std::string_view time_unit() const override { return "s"; }
  GoesNaN() { declare_state({"level", "m", "", 1.0}); }
  void derivatives(double, std::span<const double> x, const gs::PlantInputs&,
                   std::span<double> dxdt) const override {
    dxdt[0] = x[0] > 1.5 ? std::numeric_limits<double>::quiet_NaN() : 1.0;
  }
};

struct PlantBoom : std::runtime_error {
  PlantBoom() : std::runtime_error("boom from the plant") {}
};

// Throws once t passes 0.3, from inside the solver's callback.
class Throws final : public gs::Plant {
 public:
  std::string_view time_unit() const override { return "s"; }
  Throws() { declare_state({"x", "", "", 0.0}); }
  void derivatives(double t, std::span<const double>, const gs::PlantInputs&,
                   std::span<double> dxdt) const override {
    if (t > 0.3)
      throw PlantBoom();
    dxdt[0] = 1.0;
  }
};

struct Held {
  explicit Held(const gs::Plant& plant)
      : inputs(plant.nominal_inputs()),
        disturbances(plant.nominal_disturbances()),
        parameters(plant.default_parameters()) {}
  gs::PlantInputs view() const { return {inputs, disturbances, parameters}; }
  std::vector<double> inputs;
  std::vector<double> disturbances;
  std::vector<double> parameters;
};

gs::IntegratorSettings settings_for(IntegrationMethod method, double tol = 1e-8) {
  gs::IntegratorSettings settings;
  settings.method = method;
  settings.rtol = tol;
  settings.atol = tol;
  return settings;
}

class EveryMethod : public ::testing::TestWithParam<IntegrationMethod> {};

TEST_P(EveryMethod, LinearDecayMatchesTheExactSolution) {
  for (const double tol : {1e-6, 1e-8, 1e-10}) {
    SCOPED_TRACE(tol);
    const LinearDecay plant;
    Held held(plant);
    const auto integrator = gs::make_integrator(plant, settings_for(GetParam(), tol));
    std::vector<double> x = plant.default_initial_state();
    const double dt = 0.25;
    // The input changes at every interval, so the exact solution is chained interval by interval.
    std::vector<double> exact = x;
    double worst = 0.0;
    for (int k = 0; k < 40; ++k) {
      held.inputs = {std::sin(0.3 * k), 1.0 + 0.5 * std::cos(0.2 * k)};
      integrator->advance(held.view(), k * dt, dt, x);
      for (std::size_t i = 0; i < 2; ++i) {
        exact[i] = LinearDecay::exact(exact[i], held.parameters[i], held.inputs[i], dt);
        worst = std::max(worst, std::abs(x[i] - exact[i]) / (tol * (1.0 + std::abs(exact[i]))));
      }
    }
    // Local tolerances accumulate over 40 intervals; a few hundred times the tolerance is
    // still far below the error of a method that ignores them.
    EXPECT_LT(worst, 300.0);
  }
}

TEST_P(EveryMethod, OscillatorKeepsItsEnergyAndPhase) {
  const Oscillator plant;
  const Held held(plant);
  const double tol = 1e-10;
  const auto integrator = gs::make_integrator(plant, settings_for(GetParam(), tol));
  std::vector<double> x = plant.default_initial_state();
  const double w = held.parameters[0];
  const double dt = 0.1;
  const int steps = 100;  // three periods
  for (int k = 0; k < steps; ++k)
    integrator->advance(held.view(), k * dt, dt, x);
  const double t = steps * dt;
  const double energy = 0.5 * (x[1] * x[1] + w * w * x[0] * x[0]);
  EXPECT_NEAR(energy, 0.5 * w * w, 1e-6);
  EXPECT_NEAR(x[0], std::cos(w * t), 1e-6);
  EXPECT_NEAR(x[1], -w * std::sin(w * t), 1e-6);
}

TEST_P(EveryMethod, TooManyStepsIsAnIntegrationErrorNamingMethodAndState) {
  const Oscillator plant;
  const Held held(plant);
  auto settings = settings_for(GetParam(), 1e-10);
  settings.max_steps = 5;
  const auto integrator = gs::make_integrator(plant, settings);
  std::vector<double> x = plant.default_initial_state();
  try {
    integrator->advance(held.view(), 0.0, 10.0, x);
    FAIL() << "expected an IntegrationError";
  } catch (const gs::IntegrationError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(gs::method_name(GetParam())), std::string::npos) << message;
    EXPECT_NE(message.find("state"), std::string::npos) << message;
    EXPECT_NE(message.find("q="), std::string::npos) << message;
    EXPECT_NE(message.find("p="), std::string::npos) << message;
    EXPECT_NE(message.find("too many steps"), std::string::npos) << message;
  }
  // A failed interval leaves the caller's state as it was.
  EXPECT_EQ(x, plant.default_initial_state());
}

TEST_P(EveryMethod, NonFiniteDerivativeIsAnIntegrationError) {
  const GoesNaN plant;
  const Held held(plant);
  const auto integrator = gs::make_integrator(plant, settings_for(GetParam()));
  std::vector<double> x = plant.default_initial_state();
  EXPECT_THROW(integrator->advance(held.view(), 0.0, 1.0, x), gs::IntegrationError);
  // And the integrator is still usable afterwards.
  x = {0.0};
  integrator->advance(held.view(), 0.0, 1.0, x);
  EXPECT_NEAR(x[0], 1.0, 1e-6);
}

TEST_P(EveryMethod, ExceptionFromThePlantIsRethrown) {
  const Throws plant;
  const Held held(plant);
  const auto integrator = gs::make_integrator(plant, settings_for(GetParam()));
  std::vector<double> x = plant.default_initial_state();
  EXPECT_THROW(integrator->advance(held.view(), 0.0, 1.0, x), PlantBoom);
  // The stored exception does not leak into the next interval.
  x = {0.0};
  integrator->advance(held.view(), 0.0, 0.2, x);
  EXPECT_NEAR(x[0], 0.2, 1e-6);
}

TEST_P(EveryMethod, AdvanceDoesNotAllocate) {
  const LinearDecay plant;
  const Held held(plant);
  const auto integrator = gs::make_integrator(plant, settings_for(GetParam()));
  std::vector<double> x = plant.default_initial_state();
  integrator->advance(held.view(), 0.0, 0.5, x);
  g_allocations = 0;
  g_counting = true;
  for (int k = 1; k < 20; ++k)
    integrator->advance(held.view(), k * 0.5, 0.5, x);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST_P(EveryMethod, ZeroIntervalLeavesTheStateAlone) {
  const LinearDecay plant;
  const Held held(plant);
  const auto integrator = gs::make_integrator(plant, settings_for(GetParam()));
  std::vector<double> x = plant.default_initial_state();
  integrator->advance(held.view(), 3.0, 0.0, x);
  EXPECT_EQ(x, plant.default_initial_state());
}

TEST_P(EveryMethod, WrongStateSizeIsRefused) {
  const LinearDecay plant;
  const Held held(plant);
  const auto integrator = gs::make_integrator(plant, settings_for(GetParam()));
  std::vector<double> x(3, 0.0);
  EXPECT_THROW(integrator->advance(held.view(), 0.0, 1.0, x), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Integrators, EveryMethod,
                         ::testing::Values(IntegrationMethod::cvode_bdf,
                                           IntegrationMethod::cvode_adams,
                                           IntegrationMethod::arkode_erk, IntegrationMethod::dopri5,
                                           IntegrationMethod::dp45),
                         [](const auto& test) { return std::string(gs::method_name(test.param)); });

TEST(IntegratorSettings, MethodNamesAreInDeclarationOrder) {
  EXPECT_EQ(gs::method_names(),
            (std::vector<std::string>{"cvode_bdf", "cvode_adams", "arkode_erk", "dopri5", "dp45"}));
}

TEST(IntegratorSettings, EveryKeyIsOptional) {
  const auto settings = gs::parse_integrator_settings(gs::ConfigNode::parse("{}", "test"));
  const gs::IntegratorSettings defaults;
  EXPECT_EQ(settings.method, defaults.method);
  EXPECT_EQ(settings.rtol, defaults.rtol);
  EXPECT_EQ(settings.atol, defaults.atol);
  EXPECT_EQ(settings.max_steps, defaults.max_steps);
}

TEST(IntegratorSettings, ReadsEveryKey) {
  const auto settings = gs::parse_integrator_settings(gs::ConfigNode::parse(
      "{method: arkode_erk, rtol: 1.0e-6, atol: 1.0e-9, max_steps: 123}", "test"));
  EXPECT_EQ(settings.method, IntegrationMethod::arkode_erk);
  EXPECT_EQ(settings.rtol, 1e-6);
  EXPECT_EQ(settings.atol, 1e-9);
  EXPECT_EQ(settings.max_steps, 123u);
}

void expect_config_error(const std::string& yaml, const std::string& fragment) {
  try {
    gs::parse_integrator_settings(gs::ConfigNode::parse(yaml, "test"));
    ADD_FAILURE() << "expected a ConfigError for " << yaml;
  } catch (const gs::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(IntegratorSettings, RefusesBadValues) {
  expect_config_error("{method: rk4}", "dopri5");
  expect_config_error("{rtol: 0}", "positive number");
  expect_config_error("{atol: -1.0e-8}", "positive number");
  expect_config_error("{max_steps: 0}", "positive");
  expect_config_error("{rtoll: 1.0e-8}", "rtol");
}

TEST(IntegratorSettings, SettingsBuiltInCodeAreCheckedToo) {
  const LinearDecay plant;
  auto settings = settings_for(IntegrationMethod::dopri5, 0.0);
  EXPECT_THROW(gs::make_integrator(plant, settings), gs::ConfigError);
  settings = settings_for(IntegrationMethod::cvode_bdf);
  settings.max_steps = 0;
  EXPECT_THROW(gs::make_integrator(plant, settings), gs::ConfigError);
}

}  // namespace
