// The violation metrics of constraints.hpp against trajectories computed by hand: the
// first-order plant's step response in closed form, and short sequences written out.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/constraints.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

// plants/first_order under a constant input u from x(0) = 0: x(t) = K u (1 - exp(-t/tau)),
// rising to K u = 3 past the limit 2.5.
constexpr double kGain = 2.0;
constexpr double kInput = 1.5;
constexpr double kTau = 0.5;
constexpr double kDt = 0.1;
constexpr std::size_t kSteps = 30;
constexpr double kMax = 2.5;

double step_response(double t) {
  return kGain * kInput * (1.0 - std::exp(-t / kTau));
}

Constraint upper_limit_on_x() {
  return {.kind = ConstrainedKind::state, .name = "x", .max = kMax};
}

// The metrics of `samples` (x_k at t_k = k dt) under x <= kMax.
ViolationMetrics monitored(const std::vector<double>& samples, const std::vector<double>& times) {
  ConstraintMonitor monitor({upper_limit_on_x()});
  for (std::size_t k = 0; k < samples.size(); ++k)
    monitor.observe(times[k], kDt, std::vector<double>{samples[k]});
  return monitor.summaries()[0].level;
}

// What the metrics must be, from the formula rather than by stepping: x crosses kMax at
// t* = tau ln(K u / (K u - max)) = 0.5 ln 6 = 0.896, so the first sample outside is the first
// k with k dt > t*, and every later one is outside (x rises monotonically). With a = dt / tau,
//   sum_{k=first}^{N-1} (x(t_k) - max) = n (K u - max) - K u e^{-a first} (1 - e^{-a n}) / (1 -
//   e^{-a}),
// n = N - first, the geometric series summed in closed form.
struct Expected {
  std::size_t first = 0;
  std::size_t count = 0;
  double largest = 0.0;
  double integrated = 0.0;
  double first_time = 0.0;
};

Expected expected_metrics() {
  const double final_value = kGain * kInput;
  const double crossing = kTau * std::log(final_value / (final_value - kMax));
  Expected e;
  e.first = static_cast<std::size_t>(std::ceil(crossing / kDt));
  e.count = kSteps - e.first;
  const double a = kDt / kTau;
  const double n = static_cast<double>(e.count);
  const double sum = n * (final_value - kMax) - final_value *
                                                    std::exp(-a * static_cast<double>(e.first)) *
                                                    (1.0 - std::exp(-a * n)) / (1.0 - std::exp(-a));
  e.integrated = kDt * sum;
  e.largest = step_response(static_cast<double>(kSteps - 1) * kDt) - kMax;
  e.first_time = static_cast<double>(e.first) * kDt;
  return e;
}

void expect_metrics(const ViolationMetrics& m, const Expected& e, double tolerance) {
  EXPECT_EQ(m.steps_violated, e.count);
  EXPECT_NEAR(m.largest_violation, e.largest, tolerance);
  EXPECT_NEAR(m.integrated_violation, e.integrated, tolerance);
  ASSERT_TRUE(m.first_violation_time.has_value());
  EXPECT_NEAR(*m.first_violation_time, e.first_time, 1e-9);
}

TEST(ConstraintMetrics, TheStepResponseMatchesTheHandComputedMetrics) {
  const Expected e = expected_metrics();
  ASSERT_EQ(e.first, 9u);  // t* = 0.896: the sample at 0.9 is the first one above
  ASSERT_EQ(e.count, 21u);
  std::vector<double> samples, times;
  for (std::size_t k = 0; k < kSteps; ++k) {
    times.push_back(static_cast<double>(k) * kDt);
    samples.push_back(step_response(times.back()));
  }
  expect_metrics(monitored(samples, times), e, 1e-9);
  // The sample before the crossing is inside, the one after outside.
  EXPECT_GT(upper_limit_on_x().margin(samples[e.first - 1]), 0.0);
  EXPECT_LT(upper_limit_on_x().margin(samples[e.first]), 0.0);
}

// The real plant through the closed loop (open_loop holding u), sampled as the loop charges
// its cost: x_k before step k's act(). dopri5 at 1e-12 keeps every sample within 1e-9 of the
// closed form, so the metrics agree with the formula's to 1e-8.
TEST(ConstraintMetrics, TheFirstOrderPlantThroughTheLoopFollowsTheClosedForm) {
  const auto experiment =
      Experiment::parse(std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR +
                            R"("]
plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}}
integrator: {method: dopri5, rtol: 1.0e-12, atol: 1.0e-12}
loop: {dt: 0.1, controlled: [x]}
scenarios: {step: {steps: 30, setpoints: {x: 0}}}
controllers: {hold: {plugin: open_loop, settings: {inputs: {u: [1.5]}}}}
)",
                        "first_order_step.yaml");
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  experiment->create_controller("hold"));
  loop.begin_sub_episode(experiment->scenario("step"), 0, 0, false);
  std::vector<double> samples, times;
  while (loop.step() < kSteps) {
    const Observation observation = loop.observe();
    times.push_back(observation.time());
    samples.push_back(loop.state()[0]);
    EXPECT_NEAR(samples.back(), step_response(times.back()), 1e-9) << "step " << loop.step();
    loop.act(observation);
  }
  ASSERT_EQ(samples.size(), kSteps);
  const Expected e = expected_metrics();
  expect_metrics(monitored(samples, times), e, 1e-8);
}

TEST(ConstraintMetrics, AConstraintThatNeverBindsMeasuresNothing) {
  Constraint c = upper_limit_on_x();
  c.max = 3.5;
  c.min = -1.0;
  ConstraintMonitor monitor({c});
  for (std::size_t k = 0; k < kSteps; ++k) {
    const double t = static_cast<double>(k) * kDt;
    monitor.observe(t, kDt, std::vector<double>{step_response(t)});
  }
  EXPECT_EQ(monitor.summaries()[0], ViolationSummary{});
  EXPECT_EQ(monitor.summaries()[0].level.steps_violated, 0u);
  EXPECT_EQ(monitor.summaries()[0].level.integrated_violation, 0.0);
  EXPECT_FALSE(monitor.summaries()[0].level.first_violation_time.has_value());
  EXPECT_TRUE(to_json(c, monitor.summaries()[0])["level"]["first_violation_time"].is_null());
}

TEST(ConstraintMetrics, MinAndMaxAreBothMeasuredInOneRun) {
  const Constraint c{.name = "T", .min = 1.0, .max = 2.0};
  ConstraintMonitor monitor({c});
  // Below by 0.5, inside, on the limit (inside), above by 0.25, below by 1.5.
  const std::vector<double> values = {0.5, 1.5, 2.0, 2.25, -0.5};
  const double dt = 0.5;
  for (std::size_t k = 0; k < values.size(); ++k)
    monitor.observe(static_cast<double>(k) * dt, dt, std::vector<double>{values[k]});
  const ViolationMetrics& m = monitor.summaries()[0].level;
  EXPECT_EQ(m.steps_violated, 3u);
  EXPECT_DOUBLE_EQ(m.largest_violation, 1.5);
  EXPECT_DOUBLE_EQ(m.integrated_violation, (0.5 + 0.25 + 1.5) * dt);
  EXPECT_EQ(m.first_violation_time, std::optional<double>(0.0));
}

TEST(ConstraintMetrics, TheSignedMarginIsTheDistanceToTheNearerLimit) {
  const Constraint c{.name = "T", .min = 1.0, .max = 2.0};
  EXPECT_DOUBLE_EQ(c.margin(1.25), 0.25);
  EXPECT_DOUBLE_EQ(c.margin(1.75), 0.25);
  EXPECT_DOUBLE_EQ(c.margin(2.0), 0.0);
  EXPECT_DOUBLE_EQ(c.margin(2.5), -0.5);
  EXPECT_DOUBLE_EQ(c.margin(0.0), -1.0);
  EXPECT_DOUBLE_EQ(c.violation(0.0), 1.0);
  EXPECT_DOUBLE_EQ(c.violation(1.5), 0.0);
  const Constraint lower_only{.name = "h", .min = 0.2};
  EXPECT_DOUBLE_EQ(lower_only.margin(5.2), 5.0);
  EXPECT_EQ(lower_only.rate_margin(100.0), std::numeric_limits<double>::infinity());
}

TEST(ConstraintMetrics, AStepLargerThanTheRateIsOneViolationOfItsExcess) {
  const Constraint c{.kind = ConstrainedKind::input, .name = "u", .max_rate = 1.0};
  ConstraintMonitor monitor({c});
  ASSERT_TRUE(monitor.needs_moves());
  // u = 0, 0, 3, 3, 2.5: one move of 3, one of -0.5 (within).
  const std::vector<double> inputs = {0.0, 0.0, 3.0, 3.0, 2.5};
  double previous = 0.0;
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const std::vector<double> moves = {inputs[k] - previous};
    monitor.observe(static_cast<double>(k) * kDt, kDt, std::vector<double>{inputs[k]}, moves);
    previous = inputs[k];
  }
  const ViolationSummary& s = monitor.summaries()[0];
  EXPECT_EQ(s.rate.steps_violated, 1u);
  EXPECT_DOUBLE_EQ(s.rate.largest_violation, 2.0);
  EXPECT_DOUBLE_EQ(s.rate.integrated_violation, 2.0 * kDt);
  EXPECT_EQ(s.rate.first_violation_time, std::optional<double>(2.0 * kDt));
  EXPECT_EQ(s.level, ViolationMetrics{});  // no min or max: nothing measured there
  EXPECT_DOUBLE_EQ(c.rate_margin(-3.0), -2.0);
  const nlohmann::json json = to_json(c, s);
  EXPECT_FALSE(json.contains("level"));
  EXPECT_EQ(json["rate"]["steps_violated"], 1);
  EXPECT_EQ(json["kind"], "input");
  EXPECT_EQ(json["max_rate"], 1.0);
}

TEST(ConstraintMetrics, TheJsonNamesTheIssuesMetrics) {
  Constraint c = upper_limit_on_x();
  c.hard = false;
  ViolationSummary s;
  s.level.add(0.3, 0.1, 0.5);
  const nlohmann::json expected = nlohmann::json::parse(R"({
    "variable": "x", "kind": "state", "hard": false, "max": 2.5,
    "level": {"steps_violated": 1, "largest_violation": 0.5, "integrated_violation": 0.05,
              "first_violation_time": 0.3}})");
  EXPECT_EQ(to_json(c, s), expected);
}

TEST(ConstraintMetrics, ResetGivesTheSameSummaryForTheSameSequence) {
  Constraint level = upper_limit_on_x();
  level.min = 0.5;
  const Constraint rate{.kind = ConstrainedKind::input, .name = "u", .max = 1.0, .max_rate = 0.2};
  ConstraintMonitor monitor({level, rate});
  const auto run = [&] {
    monitor.reset();
    double previous = 0.0;
    for (std::size_t k = 0; k < kSteps; ++k) {
      const double t = static_cast<double>(k) * kDt;
      const double u = std::sin(t * 3.0) * 1.4;
      const std::vector<double> values = {step_response(t), u};
      const std::vector<double> moves = {0.0, u - previous};
      monitor.observe(t, kDt, values, moves);
      previous = u;
    }
    return monitor.summaries();
  };
  const std::vector<ViolationSummary> first = run();
  EXPECT_GT(first[0].level.steps_violated, 0u);
  EXPECT_GT(first[1].level.steps_violated, 0u);
  EXPECT_GT(first[1].rate.steps_violated, 0u);
  EXPECT_EQ(run(), first);
}

TEST(ConstraintMetrics, ObservingDoesNotAllocate) {
  const Constraint rate{.kind = ConstrainedKind::input, .name = "u", .min = 0.0, .max_rate = 0.2};
  ConstraintMonitor monitor({upper_limit_on_x(), rate});
  const std::vector<double> values = {3.0, -1.0};
  const std::vector<double> moves = {0.0, 1.0};
  std::size_t allocations = 0;
  {
    const gs::testing::CountAllocations count;
    monitor.reset();
    for (std::size_t k = 0; k < kSteps; ++k)
      monitor.observe(static_cast<double>(k) * kDt, kDt, values, moves);
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(monitor.summaries()[1].rate.steps_violated, kSteps);
}

std::string refusal(const Constraint& constraint) {
  try {
    constraint.check();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

Constraint on(ConstrainedKind kind, const char* name, std::optional<double> min,
              std::optional<double> max, std::optional<double> max_rate = std::nullopt) {
  return {.kind = kind, .name = name, .min = min, .max = max, .max_rate = max_rate};
}

TEST(ConstraintRefusals, EachNamesTheVariableAndTheValue) {
  const auto state = ConstrainedKind::state;
  const auto input = ConstrainedKind::input;
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(refusal(on(state, "T", 400.0, 380.0)),
            "constraint on state 'T': min 400 is greater than max 380");
  EXPECT_EQ(refusal(on(state, "T", std::nullopt, std::nan(""))),
            "constraint on state 'T': max is nan, not a finite number");
  EXPECT_EQ(refusal(on(state, "T", -inf, std::nullopt)),
            "constraint on state 'T': min is -inf, not a finite number");
  EXPECT_EQ(refusal(on(input, "F", std::nullopt, std::nullopt, inf)),
            "constraint on input 'F': max_rate is inf, not a finite number");
  EXPECT_EQ(refusal(on(input, "F", std::nullopt, std::nullopt, -0.5)),
            "constraint on input 'F': max_rate -0.5 is negative");
  EXPECT_EQ(refusal(on(state, "T", std::nullopt, 380.0, 2.0)),
            "constraint on state 'T': max_rate 2 is only for inputs (the largest move per "
            "control interval)");
  EXPECT_EQ(refusal(on(ConstrainedKind::output, "y", std::nullopt, std::nullopt, 1.0)),
            "constraint on output 'y': max_rate 1 is only for inputs (the largest move per "
            "control interval)");
  EXPECT_EQ(refusal(on(state, "h", std::nullopt, std::nullopt)),
            "constraint on state 'h': no min, max or max_rate: a constraint needs a limit");
  // What is allowed: equal limits, a zero rate (an input that may not move).
  EXPECT_EQ(refusal(on(input, "F", 1.0, 1.0, 0.0)), "");
}

TEST(ConstraintRefusals, TheMonitorChecksItsConstraints) {
  EXPECT_THROW(ConstraintMonitor({on(ConstrainedKind::state, "T", 2.0, 1.0)}), ConfigError);
}

TEST(ConstraintRefusals, ObserveRefusesWhatItCannotMeasure) {
  ConstraintMonitor monitor({upper_limit_on_x()});
  const auto message = [&](double time, double dt, std::vector<double> values) -> std::string {
    try {
      monitor.observe(time, dt, values);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(message(0.0, 0.1, {}), "constraint monitor: 0 values for 1 constraints");
  EXPECT_EQ(message(0.2, 0.0, {1.0}),
            "constraint monitor: the control interval 0 at time 0.2 is not positive and finite");
  EXPECT_EQ(message(0.3, 0.1, {std::nan("")}),
            "constraint on state 'x': the value at time 0.3 is nan, not a finite number");
  ConstraintMonitor rate({on(ConstrainedKind::input, "u", std::nullopt, std::nullopt, 1.0)});
  try {
    rate.observe(0.0, 0.1, std::vector<double>{0.0});
    ADD_FAILURE() << "no moves accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "constraint monitor: 0 moves for 1 constraints, some with a max_rate");
  }
}

}  // namespace
}  // namespace gs
