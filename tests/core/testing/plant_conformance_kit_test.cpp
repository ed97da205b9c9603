// The conformance kit's checks on plants made to break each of them, and on one that breaks
// none: every check of gainsched/testing/plant_conformance.hpp must be able to fail.

#define GAINSCHED_PLANT_CONFORMANCE_COUNT_ALLOCATIONS
#include "gainsched/testing/plant_conformance.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <string>
#include <vector>

// The plants below declare only the fields each check reads.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace {

namespace conformance = gs::conformance;
using ::testing::HasSubstr;

std::string message_of(const ::testing::AssertionResult& result) {
  return result.message();
}

// x' = -a (x - u) + d: one state, one input, one disturbance, one parameter; `jacobian_error`
// scales the analytic Jacobian by (1 + jacobian_error).
class Lag : public gs::Plant {
 public:
  std::string_view time_unit() const override { return "s"; }
  explicit Lag(double jacobian_error = 0.0) : jacobian_error_(jacobian_error) {
    declare_state({.name = "x", .unit = "m", .initial = 1.0, .lower = 0.0, .upper = 10.0});
    declare_input({.name = "u", .unit = "m", .lower = 0.0, .upper = 2.0, .nominal = 1.0});
    declare_disturbance({.name = "d", .unit = "m/s", .nominal = 0.0});
    declare_parameter({.name = "a", .unit = "1/s", .default_value = 0.5});
  }
  void derivatives(double, std::span<const double> x, const gs::PlantInputs& held,
                   std::span<double> dxdt) const override {
    dxdt[0] = -held.parameters[0] * (x[0] - held.inputs[0]) + held.disturbances[0];
  }
  bool has_jacobian() const override { return true; }
  void jacobian(double, std::span<const double>, const gs::PlantInputs& held,
                std::span<double> dfdx) const override {
    dfdx[0] = -held.parameters[0] * (1.0 + jacobian_error_);
  }

 protected:
  // For plants that declare their own variables.
  struct Empty {};
  explicit Lag(Empty) {}

 private:
  double jacobian_error_ = 0.0;
};

std::vector<conformance::OperatingPoint> points_of(const gs::Plant& plant) {
  return conformance::sample_points(plant, conformance::Options{});
}

TEST(PlantConformanceKit, AWellBehavedPlantPassesEveryCheck) {
  const Lag plant;
  const auto points = points_of(plant);
  EXPECT_TRUE(conformance::check_names(plant));
  EXPECT_TRUE(conformance::check_units(plant));
  EXPECT_TRUE(conformance::check_bounds(plant));
  EXPECT_TRUE(conformance::check_sizes(plant));
  EXPECT_TRUE(conformance::check_derivatives(plant, points));
  EXPECT_TRUE(conformance::check_jacobian(plant, points, 1e-5, 1e-8));
  ASSERT_TRUE(conformance::allocation_counter_works());
  EXPECT_TRUE(conformance::check_no_allocation(plant, points));
  EXPECT_TRUE(conformance::check_concurrent_episodes(plant, conformance::Options{}));
}

TEST(PlantConformanceKit, RandomPointsAreSeededAndInsideTheBounds) {
  class Box : public Lag {
   public:
    Box() : Lag(Empty{}) {
      declare_state({.name = "bounded", .unit = "1", .initial = 2.0, .lower = 1.0, .upper = 3.0});
      declare_state({.name = "free", .unit = "1", .initial = 5.0});
      declare_state({.name = "zero", .unit = "1", .initial = 0.0, .lower = 0.0});
      declare_input({.name = "u", .unit = "1", .lower = -1.0, .upper = 1.0, .nominal = 0.0});
    }
    void derivatives(double, std::span<const double>, const gs::PlantInputs&,
                     std::span<double> dxdt) const override {
      for (double& v : dxdt)
        v = 0.0;
    }
  };
  const Box plant;
  conformance::Options options;
  options.random_points = 200;
  const auto points = conformance::sample_points(plant, options);
  ASSERT_EQ(points.size(), 201u);
  EXPECT_EQ(points[0].label, "defaults");
  EXPECT_TRUE(points[0].state.empty());
  for (std::size_t k = 1; k < points.size(); ++k) {
    const auto& x = points[k].state;
    ASSERT_EQ(x.size(), 3u);
    EXPECT_TRUE(x[0] >= 1.0 && x[0] < 3.0) << x[0];
    EXPECT_TRUE(x[1] >= 0.0 && x[1] < 10.0) << x[1];  // 5 -+ max(|5|, 1)
    EXPECT_TRUE(x[2] >= 0.0 && x[2] < 1.0) << x[2];   // [0, 0 + max(|0|, 1))
    EXPECT_TRUE(points[k].inputs[0] >= -1.0 && points[k].inputs[0] < 1.0);
  }
  const auto again = conformance::sample_points(plant, options);
  EXPECT_EQ(again[7].state, points[7].state);
  options.seed += 1;
  EXPECT_NE(conformance::sample_points(plant, options)[7].state, points[7].state);
}

TEST(PlantConformanceKit, NamesMustBePlainAndUnique) {
  class BadNames : public Lag {
   public:
    BadNames() : Lag(Empty{}) {
      declare_state({.name = "T", .unit = "K"});
      declare_state({.name = "", .unit = "K"});
      declare_state({.name = "time", .unit = "s"});
      declare_state({.name = "a,b", .unit = "1"});
      declare_input({.name = "T", .unit = "K", .lower = 0.0, .upper = 1.0});
      declare_parameter({.name = "T", .unit = "K"});  // parameters have their own namespace
    }
  };
  const auto result = conformance::check_names(BadNames{});
  EXPECT_FALSE(result);
  EXPECT_THAT(message_of(result), HasSubstr("4 problem(s)"));
  EXPECT_THAT(message_of(result), HasSubstr("a state has an empty name"));
  EXPECT_THAT(message_of(result), HasSubstr("state 'time' takes the name of a trajectory column"));
  EXPECT_THAT(message_of(result), HasSubstr("state 'a,b': character ','"));
  EXPECT_THAT(message_of(result),
              HasSubstr("input 'T': the name is used twice among states, inputs and disturbances"));
}

TEST(PlantConformanceKit, EveryVariableNeedsAUnit) {
  class NoUnits : public Lag {
   public:
    NoUnits() : Lag(Empty{}) {
      declare_state({.name = "x", .unit = "m"});
      declare_input({.name = "u", .unit = "", .lower = 0.0, .upper = 1.0});
      declare_parameter({.name = "k", .unit = ""});
    }
  };
  const auto result = conformance::check_units(NoUnits{});
  EXPECT_FALSE(result);
  EXPECT_THAT(message_of(result), HasSubstr("2 problem(s)"));
  EXPECT_THAT(message_of(result), HasSubstr("input 'u' has no unit"));
  EXPECT_THAT(message_of(result), HasSubstr("parameter 'k' has no unit"));
}

TEST(PlantConformanceKit, TheTimeUnitIsOneOfTheDocumentedSet) {
  class Unitless : public Lag {
   public:
    explicit Unitless(std::string_view unit) : unit_(unit) {}
    std::string_view time_unit() const override { return unit_; }

   private:
    std::string_view unit_;
  };
  for (std::string_view unit : {"ms", "s", "min", "h", "d"})
    EXPECT_TRUE(conformance::check_units(Unitless{unit})) << unit;
  for (std::string_view unit : {"", "sec", "minutes", "min,s"}) {
    const auto result = conformance::check_units(Unitless{unit});
    EXPECT_FALSE(result) << unit;
    EXPECT_THAT(message_of(result),
                HasSubstr("time_unit() is '" + std::string(unit) + "', not one of ms s min h d"));
  }
}

TEST(PlantConformanceKit, DefaultsMustLieInsideTheBounds) {
  class BadBounds : public Lag {
   public:
    BadBounds() : Lag(Empty{}) {
      declare_state({.name = "x", .unit = "m", .initial = 11.0, .lower = 0.0, .upper = 10.0});
      declare_state({.name = "y", .unit = "m", .initial = 1.0});
      declare_input({.name = "u", .unit = "m", .lower = 1.0, .upper = 1.0, .nominal = 1.0});
      declare_input({.name = "v", .unit = "m", .lower = 0.0, .upper = 1.0, .nominal = 2.0});
      declare_input({.name = "w",
                     .unit = "m",
                     .lower = -std::numeric_limits<double>::infinity(),
                     .upper = 1.0});
      declare_parameter({.name = "k", .unit = "1", .default_value = std::nan("")});
      declare_parameter({.name = "V", .unit = "m3", .default_value = -1.0, .lower = 0.0});
      declare_parameter(
          {.name = "r", .unit = "1", .default_value = 0.5, .lower = 1.0, .upper = 0.0});
    }
  };
  const auto result = conformance::check_bounds(BadBounds{});
  EXPECT_FALSE(result);
  EXPECT_THAT(message_of(result), HasSubstr("8 problem(s)"));
  EXPECT_THAT(message_of(result),
              HasSubstr("parameter 'V': default -1 is not a finite value in [0, inf]"));
  EXPECT_THAT(message_of(result), HasSubstr("parameter 'r': lower 1 is above upper 0"));
  EXPECT_THAT(message_of(result),
              HasSubstr("state 'x': initial 11 is not a finite value in [0, 10]"));
  EXPECT_THAT(message_of(result), HasSubstr("input 'u': bounds [1, 1]"));
  EXPECT_THAT(message_of(result), HasSubstr("input 'v': nominal 2 is not in [0, 1]"));
  EXPECT_THAT(message_of(result), HasSubstr("input 'w': bounds [-inf, 1]"));
  EXPECT_THAT(message_of(result),
              HasSubstr("parameter 'k': default nan is not a finite value in [-inf, inf]"));
}

TEST(PlantConformanceKit, APlantNeedsStatesAndInputs) {
  class Nothing : public Lag {
   public:
    Nothing() : Lag(Empty{}) {}
  };
  const auto result = conformance::check_sizes(Nothing{});
  EXPECT_FALSE(result);
  EXPECT_THAT(message_of(result), HasSubstr("the plant declares no state"));
  EXPECT_THAT(message_of(result), HasSubstr("the plant declares no input"));
}

TEST(PlantConformanceKit, DerivativesMustBeFiniteAwayFromTheDefaultsToo) {
  // Finite at the nominal input, nan above it: only the random points see it.
  class NanAboveNominal : public Lag {
    void derivatives(double t, std::span<const double> x, const gs::PlantInputs& held,
                     std::span<double> dxdt) const override {
      Lag::derivatives(t, x, held, dxdt);
      if (held.inputs[0] > 1.0)
        dxdt[0] = std::nan("");
    }
  };
  const NanAboveNominal plant;
  const std::vector<conformance::OperatingPoint> defaults{{.label = "defaults"}};
  EXPECT_TRUE(conformance::check_derivatives(plant, defaults));
  const auto result = conformance::check_derivatives(plant, points_of(plant));
  EXPECT_FALSE(result);
  EXPECT_THAT(message_of(result), HasSubstr("random point"));
  EXPECT_THAT(message_of(result), HasSubstr("dx/dt = nan"));
}

TEST(PlantConformanceKit, DerivativesMustNotWriteOutsideTheirSpan) {
  class Overrun : public Lag {
    void derivatives(double, std::span<const double>, const gs::PlantInputs&,
                     std::span<double> dxdt) const override {
      dxdt[0] = 0.0;
      dxdt.data()[1] = 0.0;  // the kit's guard value sits there
    }
  };
  const auto result = conformance::check_derivatives(Overrun{}, {{.label = "defaults"}});
  EXPECT_FALSE(result);
  EXPECT_THAT(message_of(result), HasSubstr("defaults: derivatives() wrote outside dxdt"));
}

TEST(PlantConformanceKit, AllocatingDerivativesAreCaught) {
  class Allocates : public Lag {
    void derivatives(double t, std::span<const double> x, const gs::PlantInputs& held,
                     std::span<double> dxdt) const override {
      const std::vector<double> copy(x.begin(), x.end());
      Lag::derivatives(t, copy, held, dxdt);
    }
  };
  ASSERT_TRUE(conformance::allocation_counter_works());
  const auto result = conformance::check_no_allocation(Allocates{}, {{.label = "defaults"}});
  EXPECT_FALSE(result);
  EXPECT_THAT(message_of(result), HasSubstr("defaults: derivatives() allocated 1 time(s)"));
}

TEST(PlantConformanceKit, JacobianToleranceIsRelative1e5) {
  const auto points = points_of(Lag{});
  EXPECT_TRUE(conformance::check_jacobian(Lag(1e-7), points, 1e-5, 1e-8));
  const auto result = conformance::check_jacobian(Lag(1e-4), points, 1e-5, 1e-8);
  EXPECT_FALSE(result);
  // a = 0.5: the analytic entry is -0.50005, the differences give -0.5.
  EXPECT_THAT(message_of(result),
              HasSubstr("defaults: d(dx/dt)/dx = -0.50005, differences give -0.5"));
}

// Lag's df/du is a; `error` scales it by (1 + error), and an allocating one is caught too.
class LagWithInputJacobian : public Lag {
 public:
  explicit LagWithInputJacobian(double error = 0.0, bool allocate = false)
      : error_(error), allocate_(allocate) {}
  bool has_input_jacobian() const override { return true; }
  void input_jacobian(double, std::span<const double>, const gs::PlantInputs& held,
                      std::span<double> dfdu) const override {
    if (allocate_) {
      const std::vector<double> copy(held.parameters.begin(), held.parameters.end());
      dfdu[0] = copy[0] * (1.0 + error_);
      return;
    }
    dfdu[0] = held.parameters[0] * (1.0 + error_);
  }

 private:
  double error_;
  bool allocate_;
};

TEST(PlantConformanceKit, InputJacobianIsCheckedAgainstDifferencesInTheInputs) {
  const auto points = points_of(Lag{});
  EXPECT_TRUE(conformance::check_input_jacobian(LagWithInputJacobian(1e-7), points, 1e-5, 1e-8));
  const auto result =
      conformance::check_input_jacobian(LagWithInputJacobian(1e-4), points, 1e-5, 1e-8);
  EXPECT_FALSE(result);
  EXPECT_THAT(message_of(result),
              HasSubstr("defaults: d(dx/dt)/du = 0.50005, differences give 0.5"));
  ASSERT_TRUE(conformance::allocation_counter_works());
  const auto allocating =
      conformance::check_no_allocation(LagWithInputJacobian(0.0, true), {{.label = "defaults"}});
  EXPECT_FALSE(allocating);
  EXPECT_THAT(message_of(allocating), HasSubstr("defaults: input_jacobian() allocated 1 time(s)"));
}

TEST(PlantConformanceKit, JacobianEntriesMustAllBeWritten) {
  class TwoStates : public Lag {
   public:
    TwoStates() : Lag(Empty{}) {
      declare_state({.name = "x", .unit = "1", .initial = 1.0});
      declare_state({.name = "y", .unit = "1", .initial = 1.0});
      declare_input({.name = "u", .unit = "1", .lower = 0.0, .upper = 1.0});
    }
    void derivatives(double, std::span<const double> x, const gs::PlantInputs&,
                     std::span<double> dxdt) const override {
      dxdt[0] = -x[0];
      dxdt[1] = x[0] - x[1];
    }
    void jacobian(double, std::span<const double>, const gs::PlantInputs&,
                  std::span<double> dfdx) const override {
      dfdx[0] = -1.0;  // (x, x)
      dfdx[1] = 1.0;   // (y, x)
      dfdx[3] = -1.0;  // (y, y); (x, y) left unwritten
    }
  };
  const auto result = conformance::check_jacobian(TwoStates{}, {{.label = "defaults"}}, 1e-5, 1e-8);
  EXPECT_FALSE(result);
  EXPECT_THAT(message_of(result), HasSubstr("1 problem(s)"));
  EXPECT_THAT(message_of(result), HasSubstr("defaults: d(dx/dt)/dy = nan (unwritten if nan)"));
}

TEST(PlantConformanceKit, OneSidedDifferencesAtABound) {
  // f = max(x, 0)^2 at x = 0 = lower: its derivative is 0, a central difference gives h/2.
  class Kink : public Lag {
   public:
    Kink() : Lag(Empty{}) {
      declare_state({.name = "x", .unit = "1", .initial = 0.0, .lower = 0.0});
      declare_input({.name = "u", .unit = "1", .lower = 0.0, .upper = 1.0});
    }
    void derivatives(double, std::span<const double> x, const gs::PlantInputs&,
                     std::span<double> dxdt) const override {
      const double positive = std::max(x[0], 0.0);
      dxdt[0] = positive * positive;
    }
    void jacobian(double, std::span<const double> x, const gs::PlantInputs&,
                  std::span<double> dfdx) const override {
      dfdx[0] = 2.0 * std::max(x[0], 0.0);
    }
  };
  EXPECT_TRUE(conformance::check_jacobian(Kink{}, points_of(Kink{}), 1e-5, 1e-8));
}

TEST(PlantConformanceKit, HiddenStateShowsAsConcurrentEpisodesDiffering) {
  // A call counter inside derivatives() (atomic, so the test itself has no data race): every
  // result then depends on what ran before it, on any thread.
  class Counting : public Lag {
    void derivatives(double t, std::span<const double> x, const gs::PlantInputs& held,
                     std::span<double> dxdt) const override {
      Lag::derivatives(t, x, held, dxdt);
      dxdt[0] += 1e-9 * static_cast<double>(calls_.fetch_add(1, std::memory_order_relaxed) % 7);
    }
    mutable std::atomic<unsigned> calls_{0};
  };
  conformance::Options options;
  options.methods = {gs::IntegrationMethod::dp45};
  const auto result = conformance::check_concurrent_episodes(Counting{}, options);
  EXPECT_FALSE(result);
  // Which episodes differ depends on how the threads interleave (one of them may see the same
  // call counts as the lone run did): some episode must.
  EXPECT_THAT(message_of(result),
              ::testing::ContainsRegex("dp45, episode [0-9]+ on thread [0-9]+ differs from the "
                                       "same episode run alone"));
}

TEST(PlantConformanceKit, AnEpisodeThatCannotBeIntegratedFails) {
  // x' = x^2 from x = 1 reaches infinity at t = 1, inside the first interval.
  class BlowsUp : public Lag {
    void derivatives(double, std::span<const double> x, const gs::PlantInputs&,
                     std::span<double> dxdt) const override {
      dxdt[0] = x[0] * x[0];
    }
    bool has_jacobian() const override { return false; }
  };
  conformance::Options options;
  options.methods = {gs::IntegrationMethod::cvode_bdf};
  options.threads = 2;
  const auto result = conformance::check_concurrent_episodes(BlowsUp{}, options);
  EXPECT_FALSE(result);
  EXPECT_THAT(message_of(result), HasSubstr("cvode_bdf, episode 0 (run alone): "));
}

TEST(PlantConformanceKit, UnknownSettingsMustBeRefused) {
  const auto ignores = [](const gs::ConfigNode&) { return Lag{}; };
  const auto refuses = [](const gs::ConfigNode& settings) {
    settings.allow_only({"tanks"});
    return Lag{};
  };
  const auto throws_other = [](const gs::ConfigNode&) -> Lag { throw std::runtime_error("boom"); };
  EXPECT_TRUE(conformance::check_refuses_unknown_settings(refuses));
  EXPECT_THAT(message_of(conformance::check_refuses_unknown_settings(ignores)),
              HasSubstr("an unknown settings key was accepted"));
  EXPECT_THAT(message_of(conformance::check_refuses_unknown_settings(throws_other)),
              HasSubstr("expected a ConfigError, got: boom"));
  // A plant whose settings need a key: the unknown key is added to them, not put in their place.
  const auto needs_tanks = [](const gs::ConfigNode& settings) {
    (void)settings["tanks"].as_size();  // before allow_only: a missing key is reported first
    settings.allow_only({"tanks"});
    return Lag{};
  };
  EXPECT_TRUE(conformance::check_refuses_unknown_settings(needs_tanks, "{tanks: 3}"));
  EXPECT_TRUE(conformance::check_refuses_unknown_settings(needs_tanks, "tanks: 3"));
  EXPECT_FALSE(conformance::check_refuses_unknown_settings(needs_tanks));  // tanks is missing
}

TEST(PlantConformanceKit, LoadingChecksTheDescriptorAndTheVariables) {
  gs::PluginLoader loader;
  loader.add_directory(GAINSCHED_PLUGIN_DIR);
  const auto settings = gs::ConfigNode::parse("{}", "test");
  const auto cstr = loader.create_plant("cstr", gs::PlantArgs{settings});
  EXPECT_TRUE(conformance::check_loading(loader, "cstr", "{}", *cstr));
  // Another plant as the reference: the variables differ.
  EXPECT_THAT(message_of(conformance::check_loading(loader, "cstr", "{}", Lag{})),
              HasSubstr("the plant loaded by name declares other variables or defaults"));
  // A controller's name: the loader refuses it as a plant.
  EXPECT_THAT(message_of(conformance::check_loading(loader, "pid", "{}", *cstr)),
              HasSubstr("'pid' is a controller plugin"));
}

}  // namespace
