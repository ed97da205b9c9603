// gs::state_jacobian / input_jacobian / disturbance_jacobian (plant_derivatives.hpp): analytic
// where the plant has it, differences otherwise, against derivatives written out in the test.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gainsched/error.hpp"
#include "gainsched/plant_derivatives.hpp"
#include "plant_test_support.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

class FourTankDerivatives : public testing::PlantFixture {
 protected:
  FourTankDerivatives() : PlantFixture("four_tank") {}
};

// dh/dt is linear in the pump voltages: df/du is the pump gains split by gamma over the areas
// (A_i = 1 m2): gamma k on the lower tank of a pump, (1 - gamma) k on the upper tank of the other.
const std::vector<double> kFourTankDfDu = {
    0.2 * 0.00085, 0.0,           0.0,           0.8 * 0.00085,  // column v1: h1, h2, h3, h4
    0.0,           0.2 * 0.00095, 0.8 * 0.00095, 0.0,            // column v2
};

TEST_F(FourTankDerivatives, TheAnalyticInputJacobianIsThePumpGainsOverTheAreas) {
  ASSERT_TRUE(plant().has_input_jacobian());
  const std::vector<double> x = plant().default_initial_state();
  std::vector<double> dfdu(8, -1.0), scratch(derivative_scratch_size(plant()));
  input_jacobian(plant(), 0.0, x, {inputs_, disturbances_, parameters_}, dfdu, scratch);
  for (std::size_t i = 0; i < 8; ++i)
    EXPECT_DOUBLE_EQ(dfdu[i], kFourTankDfDu[i]) << "entry " << i;
}

TEST_F(FourTankDerivatives, DifferencesInTheInputsAgreeAlsoAtABound) {
  const std::vector<double> x = plant().default_initial_state();
  std::vector<double> scratch(derivative_scratch_size(plant()));
  // v1 at its lower bound 0.1: the step goes one-sided into the range.
  for (const double v1 : {4.7, 0.1}) {
    inputs_[0] = v1;
    std::vector<double> dfdu(8, -1.0);
    difference_jacobian(plant(), DifferentiatedVariable::inputs, 0.0, x,
                        {inputs_, disturbances_, parameters_}, dfdu, scratch);
    for (std::size_t i = 0; i < 8; ++i)
      EXPECT_NEAR(dfdu[i], kFourTankDfDu[i], 1e-12) << "v1 = " << v1 << ", entry " << i;
  }
}

TEST_F(FourTankDerivatives, ScratchAndSizesAreChecked) {
  const std::vector<double> x = plant().default_initial_state();
  std::vector<double> dfdu(8), small(3);
  try {
    input_jacobian(plant(), 0.0, x, {inputs_, disturbances_, parameters_}, dfdu, small);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("scratch of 3 doubles, 16 needed"));
  }
  std::vector<double> wrong(7), scratch(derivative_scratch_size(plant()));
  try {
    input_jacobian(plant(), 0.0, x, {inputs_, disturbances_, parameters_}, wrong, scratch);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("a 4 x 2 Jacobian needs 8 entries, got 7"));
  }
}

class PaperCstrDerivatives : public testing::PlantFixture {
 protected:
  PaperCstrDerivatives() : PlantFixture("cstr") {}
};

// dCa/dt = (Fin Caf - Fout Ca) / V - rA: d(dCa/dt)/dCaf = Fin / V; nothing else depends on Caf.
TEST_F(PaperCstrDerivatives, TheDisturbanceJacobianIsTheFeedOverTheVolume) {
  const std::vector<double> x = plant().default_initial_state();  // V = 102
  std::vector<double> dfdd(5, -1.0), scratch(derivative_scratch_size(plant()));
  disturbance_jacobian(plant(), 0.0, x, {inputs_, disturbances_, parameters_}, dfdd, scratch);
  EXPECT_NEAR(dfdd[0], 100.0 / 102.0, 1e-10);
  for (std::size_t i = 1; i < 5; ++i)
    EXPECT_NEAR(dfdd[i], 0.0, 1e-12) << "entry " << i;
}

// The analytic df/dx and df/du of the paper's CSTR agree with differences through the library's
// own rule (the conformance kit checks the same at random points with its tolerance).
TEST_F(PaperCstrDerivatives, AnalyticAndDifferenceJacobiansAgree) {
  const std::vector<double> x = {0.5, 0.3, 0.1, 330.0, 101.0};
  const PlantInputs held{inputs_, disturbances_, parameters_};
  std::vector<double> scratch(derivative_scratch_size(plant()));
  for (const auto variable : {DifferentiatedVariable::states, DifferentiatedVariable::inputs}) {
    const std::size_t m = variable == DifferentiatedVariable::states ? 5 : 2;
    std::vector<double> exact(5 * m), numeric(5 * m);
    if (variable == DifferentiatedVariable::states)
      state_jacobian(plant(), 0.0, x, held, exact, scratch);
    else
      input_jacobian(plant(), 0.0, x, held, exact, scratch);
    difference_jacobian(plant(), variable, 0.0, x, held, numeric, scratch);
    for (std::size_t i = 0; i < 5 * m; ++i)
      EXPECT_NEAR(exact[i], numeric[i], 1e-6 * std::max(1.0, std::abs(exact[i])))
          << "columns " << m << ", entry " << i;
  }
  // Two entries by hand: d(dT/dt)/dTc = UA / (V rho Cp), d(dV/dt)/dFin = 1.
  std::vector<double> dfdu(10);
  input_jacobian(plant(), 0.0, x, held, dfdu, scratch);
  EXPECT_DOUBLE_EQ(dfdu[3], 5e4 / (101.0 * 1000.0 * 0.239));
  EXPECT_DOUBLE_EQ(dfdu[4 + 5], 1.0);
}

}  // namespace
}  // namespace gs
