// The model-integrator rule (gainsched/integrator_choice.hpp): rho dt / 3.3 explicit steps per
// control interval against kStiffStepFloor, on linear plants whose eigenvalues are known.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/integrator_choice.hpp"
#include "gainsched/plant.hpp"

namespace gs {
namespace {

// x1' = -fast x1 + u, x2' = x1 - slow x2: eigenvalues -fast and -slow.
class TwoLagPlant final : public Plant {
 public:
  TwoLagPlant(double fast, double slow) : fast_(fast), slow_(slow) {
    declare_state({"x1", "1", "fast", 0.0});
    declare_state({"x2", "1", "slow", 0.0});
    declare_input({"u", "1", "input", -1.0, 1.0, 0.0});
  }
  std::string_view time_unit() const override { return "s"; }
  void derivatives(double, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    dxdt[0] = -fast_ * x[0] + held.inputs[0];
    dxdt[1] = x[0] - slow_ * x[1];
  }

 private:
  double fast_, slow_;
};

IntegratorChoice choose(const Plant& plant, double dt, const IntegratorSettings& loop,
                        const ModelIntegratorSettings& model) {
  const std::vector<double> x{0.0, 0.0}, u{0.0}, none;
  return choose_model_integrator(plant, x, PlantInputs{u, none, none}, dt, loop, model);
}

const IntegratorSettings kLoopDp45{IntegrationMethod::dp45, 1e-7, 1e-9, 1000};
const IntegratorSettings kLoopBdf{IntegrationMethod::cvode_bdf, 1e-7, 1e-9, 1000};

TEST(IntegratorChoice, AStiffPlantGetsBdfWithTheLoopsTolerances) {
  const TwoLagPlant plant(1.0e4, 1.0);
  const IntegratorChoice choice = choose(plant, 0.1, kLoopDp45, {true, kLoopDp45});
  EXPECT_TRUE(choice.stiff);
  EXPECT_EQ(choice.settings.method, IntegrationMethod::cvode_bdf);
  EXPECT_NEAR(choice.spectral_radius, 1.0e4, 1e-6);
  EXPECT_NEAR(choice.stiffness_ratio, 1.0e4, 1e-6);
  EXPECT_NEAR(choice.explicit_step_floor, 1.0e3 / 3.3, 1e-9);
  EXPECT_EQ(choice.settings.rtol, 1e-7);
  EXPECT_EQ(choice.settings.atol, 1e-9);
  EXPECT_EQ(choice.settings.max_steps, 1000U);
  EXPECT_EQ(describe(choice),
            "cvode_bdf (auto: rho dt / 3.3 = 303 explicit steps per interval, above 200)");
}

TEST(IntegratorChoice, ANonStiffPlantGetsAnExplicitPairWhateverTheLoopUses) {
  const TwoLagPlant plant(20.0, 1.0);
  // The loop's own explicit method is kept (its results stay those of the loop's method) ...
  EXPECT_EQ(choose(plant, 0.1, kLoopDp45, {true, kLoopDp45}).settings.method,
            IntegrationMethod::dp45);
  const IntegratorSettings dopri5{IntegrationMethod::dopri5, 1e-8, 1e-8, 500};
  EXPECT_EQ(choose(plant, 0.1, dopri5, {true, dopri5}).settings.method, IntegrationMethod::dopri5);
  // ... and a loop on BDF gets dp45 for its model.
  const IntegratorChoice choice = choose(plant, 0.1, kLoopBdf, {true, kLoopBdf});
  EXPECT_FALSE(choice.stiff);
  EXPECT_EQ(choice.settings.method, IntegrationMethod::dp45);
  EXPECT_NEAR(choice.explicit_step_floor, 2.0 / 3.3, 1e-12);
  EXPECT_EQ(choice.settings.rtol, 1e-7);
}

TEST(IntegratorChoice, TheFloorIsWhereTheRuleSwitches) {
  // rho dt / 3.3 = 200 at rho = 6600 with dt = 0.1: 182 steps are explicit, 212 BDF.
  EXPECT_FALSE(choose(TwoLagPlant(6000.0, 1.0), 0.1, kLoopDp45, {true, kLoopDp45}).stiff);
  EXPECT_TRUE(choose(TwoLagPlant(7000.0, 1.0), 0.1, kLoopDp45, {true, kLoopDp45}).stiff);
}

TEST(IntegratorChoice, AForcedMethodIsHonoured) {
  const TwoLagPlant stiff(1.0e4, 1.0);
  const IntegratorSettings forced{IntegrationMethod::dp45, 1e-6, 1e-6, 100000};
  const IntegratorChoice choice = choose(stiff, 0.1, kLoopBdf, {false, forced});
  EXPECT_TRUE(choice.stiff);
  EXPECT_FALSE(choice.automatic);
  EXPECT_EQ(choice.settings.method, IntegrationMethod::dp45);
  EXPECT_EQ(choice.settings.max_steps, 100000U);
  EXPECT_EQ(describe(choice), "dp45 (forced)");
}

ModelIntegratorSettings parse(const std::string& yaml) {
  const ConfigNode node = ConfigNode::parse("integrator: " + yaml, "choice.yaml");
  return parse_model_integrator_settings(node["integrator"], kLoopDp45);
}

TEST(IntegratorChoice, ParsesAutoAndForcedSettings) {
  EXPECT_TRUE(parse("auto").automatic);
  EXPECT_EQ(parse("auto").settings.rtol, 1e-7);
  const ModelIntegratorSettings tolerances = parse("{rtol: 1.0e-10}");
  EXPECT_TRUE(tolerances.automatic);
  EXPECT_EQ(tolerances.settings.rtol, 1e-10);
  EXPECT_EQ(tolerances.settings.atol, 1e-9);
  EXPECT_TRUE(parse("{method: auto, max_steps: 7}").automatic);
  EXPECT_EQ(parse("{method: auto, max_steps: 7}").settings.max_steps, 7U);
  const ModelIntegratorSettings forced = parse("{method: cvode_adams}");
  EXPECT_FALSE(forced.automatic);
  EXPECT_EQ(forced.settings.method, IntegrationMethod::cvode_adams);
  EXPECT_THROW(parse("bdf"), ConfigError);
  EXPECT_THROW(parse("{method: rk4}"), ConfigError);
  EXPECT_THROW(parse("{method: auto, rtol: 0}"), ConfigError);
  EXPECT_THROW(parse("{step: 1}"), ConfigError);
}

}  // namespace
}  // namespace gs
