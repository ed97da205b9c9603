// The closed loop's step semantics on a plant simple enough to do by hand: dx/dt = u.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

class IntegratorPlant final : public Plant {
 public:
  std::string_view time_unit() const override { return "s"; }
  IntegratorPlant() {
    declare_state({"x", "m", "", 0.0});
    declare_input({"u", "m/s", "", -10.0, 10.0, 0.0});
  }
  void derivatives(double, std::span<const double>, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    dxdt[0] = held.inputs[0];
  }
};

/// Applies a constant input and remembers what it was shown.
class ConstantController final : public Controller {
 public:
  explicit ConstantController(double value, std::size_t depth = 1) : value_(value), depth_(depth) {}
  std::unique_ptr<Controller> clone() const override {
    return std::make_unique<ConstantController>(*this);
  }
  std::size_t history_depth() const override { return depth_; }
  void reset() override { ++resets; }
  void compute(const Observation& observation, std::span<double> inputs) override {
    measured.push_back(observation.measurement(0)[0]);
    oldest_measured.push_back(observation.measurement(depth_ - 1)[0]);
    shown.push_back(observation.shown_setpoint(0)[0]);
    previous.push_back(observation.previous_inputs()[0]);
    inputs[0] = value_;
  }
  ParameterSpace parameter_space() const override { return {}; }
  std::vector<double> parameters() const override { return {}; }
  void set_parameters(std::span<const double>) override {}

  std::vector<double> measured, oldest_measured, shown, previous;
  int resets = 0;

 private:
  double value_;
  std::size_t depth_;
};

class ClosedLoopTest : public ::testing::Test {
 protected:
  ClosedLoopTest() {
    loop_.dt = 1.0;
    loop_.controlled_names = {"x"};
    loop_.controlled_states = {0};
    loop_.cost.setpoint_error = {1.0};
    loop_.cost.input_change = {0.5};
    loop_.initial_inputs = {0.0};
    loop_.noise.scale = {0.0};
    integrator_.method = IntegrationMethod::dopri5;
    integrator_.rtol = integrator_.atol = 1e-12;
    SubEpisode sub;
    sub.steps = 4;
    sub.setpoints = {StepSchedule({0, 2}, {1.0, 3.0})};
    sub.initial_state = {0.0};
    scenario_.name = "steps";
    scenario_.sub_episodes = {sub};
  }
  EpisodeResult run(ConstantController*& controller, double value, std::size_t depth = 1,
                    std::uint64_t seed = 0, bool noise = false, Trajectory* record = nullptr) {
    auto owned = std::make_unique<ConstantController>(value, depth);
    controller = owned.get();
    loop_runner_ = std::make_unique<ClosedLoop>(
        plant_, loop_, integrator_, PluginPtr<Controller>(nullptr, std::move(owned), "const"));
    return loop_runner_->run(scenario_, seed, noise, record);
  }

  IntegratorPlant plant_;
  LoopSettings loop_;
  IntegratorSettings integrator_;
  Scenario scenario_;
  std::unique_ptr<ClosedLoop> loop_runner_;
};

TEST_F(ClosedLoopTest, CostIsSetpointErrorBeforeTheStepPlusInputChange) {
  ConstantController* c = nullptr;
  const EpisodeResult result = run(c, 0.5);
  // x = 0, 0.5, 1, 1.5 before steps 0..3; r = 1, 1, 3, 3; u changes 0 -> 0.5 once.
  const double expected = 1.0 + 0.25 + 4.0 + 2.25 + 0.5 * 0.25;
  EXPECT_NEAR(result.total_cost, expected, 1e-10);
  EXPECT_EQ(c->measured.size(), 4u);
  EXPECT_NEAR(c->measured[3], 1.5, 1e-10);
  EXPECT_EQ(c->previous[0], 0.0);
  EXPECT_EQ(c->previous[1], 0.5);
}

TEST_F(ClosedLoopTest, InputsAreClampedToThePlantBounds) {
  ConstantController* c = nullptr;
  Trajectory record;
  auto owned = std::make_unique<ConstantController>(25.0);
  ClosedLoop loop(plant_, loop_, integrator_,
                  PluginPtr<Controller>(nullptr, std::move(owned), "c"));
  record = Trajectory(loop.trajectory_columns());
  loop.run(scenario_, 0, false, &record);
  EXPECT_EQ(record.at(0, record.column("u")), 10.0);
  EXPECT_NEAR(record.at(3, record.column("x")), 40.0, 1e-9);
  (void)c;
}

TEST_F(ClosedLoopTest, TheTimeColumnCarriesThePlantsTimeUnit) {
  ClosedLoop loop(plant_, loop_, integrator_,
                  PluginPtr<Controller>(nullptr, std::make_unique<ConstantController>(1.0), "c"));
  Trajectory record(loop.trajectory_columns());
  EXPECT_EQ(record.columns()[2], "time [s]");
  EXPECT_EQ(record.time_column(), 2u);
  loop.run(scenario_, 0, false, &record);
  EXPECT_DOUBLE_EQ(record.at(2, record.time_column()), 2.0 * loop_.dt);
  // Trajectories written before plants declared a unit headed the column plain "time".
  EXPECT_EQ(Trajectory({"sub_episode", "step", "time", "cost"}).time_column(), 2u);
  EXPECT_THROW(Trajectory({"step", "timer", "time [", "cost"}).time_column(), Error);
}

TEST_F(ClosedLoopTest, WarmupOverridesTheController) {
  loop_.warmup_steps = 2;
  loop_.warmup_inputs = {-1.0};
  loop_.initial_inputs = {-1.0};
  ConstantController* c = nullptr;
  const EpisodeResult result = run(c, 1.0);
  // x = 0, -1, -2, -1 before steps 0..3; u = -1, -1, 1, 1.
  const double expected = 1.0 + 4.0 + 25.0 + 16.0 + 0.5 * 4.0;
  EXPECT_NEAR(result.total_cost, expected, 1e-10);
  EXPECT_EQ(c->previous[2], -1.0);
}

TEST_F(ClosedLoopTest, ShownSetpointsLagAsConfigured) {
  loop_.setpoint_lags = {1};
  ConstantController* c = nullptr;
  run(c, 0.0);
  EXPECT_EQ(c->shown, (std::vector<double>{1.0, 1.0, 1.0, 3.0}));
  loop_.setpoint_lags = {};
  run(c, 0.0);
  EXPECT_EQ(c->shown, (std::vector<double>{1.0, 1.0, 3.0, 3.0}));
}

TEST_F(ClosedLoopTest, HistoryStartsFilledWithTheInitialState) {
  ConstantController* c = nullptr;
  run(c, 1.0, 3);
  EXPECT_NEAR(c->oldest_measured[0], 0.0, 1e-12);
  EXPECT_NEAR(c->oldest_measured[2], 0.0, 1e-12);
  EXPECT_NEAR(c->oldest_measured[3], 1.0, 1e-10);
}

TEST_F(ClosedLoopTest, WarmupCanRepeatTheHistoryLikeTheReference) {
  loop_.warmup_steps = 2;
  loop_.warmup_inputs = {1.0};
  loop_.warmup_repeats_history = true;
  ConstantController* c = nullptr;
  run(c, 1.0, 3);
  // Before step 2 the reference holds [x2, x1, x1], not [x2, x1, x0].
  EXPECT_NEAR(c->oldest_measured[2], 1.0, 1e-10);
  EXPECT_NEAR(c->oldest_measured[3], 1.0, 1e-10);
}

TEST_F(ClosedLoopTest, AStateLeavingItsPhysicalRangeEndsTheEpisode) {
  class BoundedPlant final : public Plant {
   public:
    std::string_view time_unit() const override { return "s"; }
    BoundedPlant() {
      declare_state({"x", "m", "", 0.0, -1.0, 2.5});
      declare_input({"u", "m/s", "", -10.0, 10.0, 0.0});
    }
    void derivatives(double, std::span<const double>, const PlantInputs& held,
                     std::span<double> dxdt) const override {
      dxdt[0] = held.inputs[0];
    }
  } plant;
  ClosedLoop loop(plant, loop_, integrator_,
                  PluginPtr<Controller>(nullptr, std::make_unique<ConstantController>(1.0), "c"));
  try {
    loop.run(scenario_, 0, false);
    FAIL() << "expected an IntegrationError";
  } catch (const IntegrationError& e) {
    // x = 1, 2, 3 after steps 0, 1, 2: step 2 leaves [-1, 2.5].
    EXPECT_THAT(e.what(), ::testing::HasSubstr("step 2"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("state x = 3"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("left its physical range [-1, 2.5]"));
  }
  loop_.check_state_ranges = false;
  EXPECT_NO_THROW(loop.run(scenario_, 0, false));
}

// A cost past the largest double used to print as `total cost inf` with exit 0; it ends the
// episode as a failure, naming the term that overflowed.
TEST_F(ClosedLoopTest, ACostThatOverflowsEndsTheEpisodeNamingTheTerm) {
  ConstantController* c = nullptr;
  const auto failure_of = [&](double input) -> std::string {
    try {
      run(c, input);
    } catch (const IntegrationError& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected an IntegrationError";
    return "";
  };
  scenario_.sub_episodes[0].setpoints = {StepSchedule({0}, {1e200})};
  EXPECT_EQ(failure_of(0.5),
            "scenario 'steps', sub-episode 0, step 0: the cost of x's setpoint error 1e+200 is inf "
            "(weight 1, loop.cost): it is not a finite number");
  // Each step's cost finite (1.7e308), their sum over four steps is not.
  scenario_.sub_episodes[0].setpoints = {StepSchedule({0}, {1e150})};
  loop_.cost.setpoint_error = {1.7e8};
  EXPECT_EQ(failure_of(0.0),
            "scenario 'steps', sub-episode 0: the sub-episode's cost, a sum of finite step costs, "
            "is inf");
  // An input's move: 10 -> -10 m/s, weight 1e307.
  loop_.cost.setpoint_error = {0.0};
  loop_.cost.input_change = {1e307};
  scenario_.sub_episodes[0].setpoints = {StepSchedule({0}, {0.0})};
  loop_.initial_inputs = {10.0};
  EXPECT_EQ(failure_of(-10.0),
            "scenario 'steps', sub-episode 0, step 0: the cost of input u's move from 10 to -10 is "
            "inf (weight 1e+307, loop.cost): it is not a finite number");
}

TEST_F(ClosedLoopTest, SubEpisodesStartFromAResetAndAddUp) {
  scenario_.sub_episodes.push_back(scenario_.sub_episodes.front());
  ConstantController* c = nullptr;
  const EpisodeResult result = run(c, 0.5);
  ASSERT_EQ(result.sub_episode_costs.size(), 2u);
  EXPECT_NEAR(result.sub_episode_costs[0], result.sub_episode_costs[1], 1e-12);
  EXPECT_NEAR(result.total_cost, 2 * result.sub_episode_costs[0], 1e-12);
  EXPECT_EQ(c->resets, 2);
}

TEST_F(ClosedLoopTest, NoiseIsSeededAndCanEnterTheState) {
  loop_.noise.distribution = NoiseDistribution::uniform;
  loop_.noise.scale = {0.1};
  ConstantController* c = nullptr;
  const double a = run(c, 0.5, 1, 7, true).total_cost;
  const std::vector<double> seen_a = c->measured;
  run(c, 0.5, 1, 7, true);
  const std::vector<double> seen_b = c->measured;
  run(c, 0.5, 1, 8, true);
  const std::vector<double> seen_other = c->measured;
  const double quiet = run(c, 0.5, 1, 7, false).total_cost;
  EXPECT_EQ(seen_a, seen_b);
  EXPECT_NE(seen_a, seen_other);
  // Measurement noise: the controller sees it, the cost (true state) does not.
  EXPECT_EQ(a, quiet);
  EXPECT_NE(seen_a[1], 0.5);
  EXPECT_LE(std::abs(seen_a[1] - 0.5), 0.1);

  loop_.noise.enters_state = true;
  const double entered = run(c, 0.5, 1, 7, true).total_cost;
  EXPECT_NE(entered, quiet);
  EXPECT_EQ(c->measured[0], 0.0);  // the initial state is not perturbed
}

// The interruption check (how the Python module honours Ctrl-C): called before every step, and
// what it throws ends the run as itself, not wrapped as a plugin's failure.
TEST(ClosedLoopInterruption, TheCheckRunsBeforeEveryStepAndItsExceptionEndsTheRun) {
  struct Interrupted {};
  IntegratorPlant plant;
  LoopSettings loop;
  loop.dt = 1.0;
  loop.controlled_names = {"x"};
  loop.controlled_states = {0};
  loop.cost.setpoint_error = {1.0};
  loop.cost.input_change = {0.0};
  loop.initial_inputs = {0.0};
  loop.noise.scale = {0.0};
  IntegratorSettings integrator;
  SubEpisode sub;
  sub.steps = 10;
  sub.setpoints = {StepSchedule({0}, {1.0})};
  sub.initial_state = {0.0};
  Scenario scenario;
  scenario.name = "s";
  scenario.sub_episodes = {sub, sub};
  auto owned = std::make_unique<ConstantController>(0.5);
  ConstantController* controller = owned.get();
  ClosedLoop closed(plant, loop, integrator, PluginPtr<Controller>(nullptr, std::move(owned), "c"));
  int checks = 0;
  closed.set_interruption_check([&checks] { ++checks; });
  closed.run(scenario, 0, false);
  EXPECT_EQ(checks, 20);
  closed.set_interruption_check([&checks] {
    if (++checks == 25)
      throw Interrupted{};
  });
  controller->measured.clear();
  EXPECT_THROW(closed.run(scenario, 0, false), Interrupted);
  EXPECT_EQ(controller->measured.size(), 4u);  // steps 0 to 3; the fifth check stopped it
  closed.set_interruption_check({});
  closed.run(scenario, 0, false);
  EXPECT_EQ(checks, 25);
}

}  // namespace
}  // namespace gs
