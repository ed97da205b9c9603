// The plugin loader: by name, by path, through GAINSCHED_PLUGIN_PATH, and each typed error.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/plugin_loader.hpp"

namespace gs {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const std::string kPluginDir = GAINSCHED_PLUGIN_DIR;
const std::string kTestPluginDir = GAINSCHED_TEST_PLUGIN_DIR;

class PluginLoaderTest : public ::testing::Test {
 protected:
  ConfigNode empty_ = ConfigNode::parse("{}", "test");
  PluginLoader loader_;
};

template <class Error, class Call>
std::string message_of(Call&& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception of the requested type";
  return "";
}

TEST_F(PluginLoaderTest, LoadsAPlantByName) {
  auto plant = loader_.create_plant("cstr", PlantArgs{empty_});
  ASSERT_TRUE(plant);
  EXPECT_EQ(plant.plugin_name(), "cstr");
  EXPECT_EQ(plant->state_count(), 5u);
  EXPECT_EQ(plant->states()[1].name, "Cb");
}

TEST_F(PluginLoaderTest, LoadsAPlantByPath) {
  auto plant = loader_.create_plant(kPluginDir + "/gainsched-plant-cstr.so", PlantArgs{empty_});
  EXPECT_EQ(plant->input_count(), 2u);
  EXPECT_EQ(plant->inputs()[0].name, "Tc");
}

TEST_F(PluginLoaderTest, ObjectsKeepTheirLibraryLoaded) {
  PluginPtr<Plant> plant;
  {
    PluginLoader short_lived;
    plant = short_lived.create_plant("cstr", PlantArgs{empty_});
  }
  // The loader is gone; the plant's code must still be mapped.
  const std::vector<double> x = plant->default_initial_state();
  const std::vector<double> u{302.0, 99.0};
  const std::vector<double> d{1.0};
  const std::vector<double> p = plant->default_parameters();
  std::vector<double> dxdt(5);
  plant->derivatives(0.0, x, PlantInputs{u, d, p}, dxdt);
  EXPECT_DOUBLE_EQ(dxdt[4], 99.0 - 100.0);  // dV/dt = Fin - Fout
}

TEST_F(PluginLoaderTest, MissingPluginSaysWhereItLooked) {
  const std::string message =
      message_of<PluginNotFoundError>([&] { loader_.create_plant("cstrr", PlantArgs{empty_}); });
  EXPECT_THAT(message,
              AllOf(HasSubstr("no plant plugin named 'cstrr'"), HasSubstr("did you mean 'cstr'"),
                    HasSubstr("gainsched-plant-cstrr.so"), HasSubstr(kPluginDir),
                    HasSubstr("GAINSCHED_PLUGIN_PATH")));
}

TEST_F(PluginLoaderTest, MissingFileByPath) {
  const std::string message = message_of<PluginNotFoundError>(
      [&] { loader_.create_plant("/nonexistent/gainsched-plant-x.so", PlantArgs{empty_}); });
  EXPECT_THAT(message, HasSubstr("/nonexistent/gainsched-plant-x.so' does not exist"));
}

TEST_F(PluginLoaderTest, WrongKindByName) {
  const Plant& plant = *loader_.create_plant("cstr", PlantArgs{empty_});
  const ControlLoop loop;
  const std::string message = message_of<PluginKindError>([&] {
    loader_.create_controller("cstr", ControllerArgs{empty_, plant, loop});
  });
  EXPECT_THAT(message, HasSubstr("'cstr' is a plant plugin"));
  EXPECT_THAT(message, HasSubstr("not a controller plugin"));
}

TEST_F(PluginLoaderTest, WrongKindByPath) {
  const std::string message = message_of<PluginKindError>([&] {
    loader_.create_optimizer(kPluginDir + "/gainsched-controller-pid.so", OptimizerArgs{empty_});
  });
  EXPECT_THAT(message,
              AllOf(HasSubstr("controller plugin 'pid'"), HasSubstr("is not a optimizer plugin")));
}

TEST_F(PluginLoaderTest, AbiMismatchIsRefusedBeforeAnythingRuns) {
  const std::string message = message_of<PluginAbiError>([&] {
    loader_.create_plant(kTestPluginDir + "/gainsched-plant-bad_abi.so", PlantArgs{empty_});
  });
  EXPECT_THAT(message, AllOf(HasSubstr("ABI version 999"),
                             HasSubstr("ABI version " + std::to_string(kAbiVersion)),
                             HasSubstr("rebuild the plugin")));
}

TEST_F(PluginLoaderTest, APlantBuiltBeforeInputJacobiansIsRefusedByItsAbiVersion) {
  const std::string message = message_of<PluginAbiError>([&] {
    loader_.create_plant(kTestPluginDir + "/gainsched-plant-previous_abi.so", PlantArgs{empty_});
  });
  EXPECT_THAT(message, AllOf(HasSubstr("ABI version 3"),
                             HasSubstr("ABI version " + std::to_string(kAbiVersion)),
                             HasSubstr("rebuild the plugin")));
}

TEST_F(PluginLoaderTest, APlantWithAnUnknownTimeUnitIsRefusedNamingTheUnitsItMayDeclare) {
  const std::string message = message_of<PluginFailure>([&] {
    loader_.create_plant(kTestPluginDir + "/gainsched-plant-timeless.so", PlantArgs{empty_});
  });
  EXPECT_THAT(message,
              AllOf(HasSubstr("plant plugin 'timeless'"),
                    HasSubstr("time_unit() is 'minutes', expected one of ms, s, min, h, d")));
}

TEST_F(PluginLoaderTest, EveryShippedPlantDeclaresItsTimeUnit) {
  // From each model's constants: the paper's CSTR (k0 = 7.2e10 1/min) and Seborg's in minutes,
  // the four tanks in seconds, the extraction cascade and the Van de Vusse reactor in hours, the
  // generic lag in seconds.
  const std::pair<const char*, const char*> expected[] = {
      {"cstr", "min"},    {"cstr_seborg", "min"},         {"first_order", "s"},
      {"four_tank", "s"}, {"multistage_extraction", "h"}, {"van_de_vusse", "h"}};
  for (const auto& [plant, unit] : expected)
    EXPECT_EQ(loader_.create_plant(plant, PlantArgs{empty_})->time_unit(), unit) << plant;
}

TEST_F(PluginLoaderTest, ALibraryWithoutDescriptorIsNotAPlugin) {
  const std::string message = message_of<PluginError>([&] {
    loader_.create_plant(kTestPluginDir + "/gainsched-not_a_plugin.so", PlantArgs{empty_});
  });
  EXPECT_THAT(message, HasSubstr("is not a gainsched plugin"));
}

TEST_F(PluginLoaderTest, FactoryExceptionIsReportedWithThePluginName) {
  const std::string message = message_of<PluginFailure>([&] {
    loader_.create_plant(kTestPluginDir + "/gainsched-plant-throwing.so", PlantArgs{empty_});
  });
  EXPECT_THAT(message, AllOf(HasSubstr("plant plugin 'throwing'"), HasSubstr("factory threw"),
                             HasSubstr("the model file could not be read")));
}

TEST_F(PluginLoaderTest, ConfigErrorFromAFactoryStaysAConfigError) {
  const ConfigNode settings = ConfigNode::parse("mode: ok\ncolour: red\n", "plant.yaml");
  const std::string message = message_of<ConfigError>([&] {
    loader_.create_plant(kTestPluginDir + "/gainsched-plant-throwing.so", PlantArgs{settings});
  });
  EXPECT_THAT(message, AllOf(HasSubstr("plant.yaml:2:1: colour: unknown key"),
                             HasSubstr("unknown key 'colour'"),
                             HasSubstr("reported by plant plugin 'throwing'")));
}

TEST_F(PluginLoaderTest, SearchesGainschedPluginPath) {
  ASSERT_EQ(::setenv("GAINSCHED_PLUGIN_PATH", ("/nonexistent:" + kTestPluginDir).c_str(), 1), 0);
  const ConfigNode settings = ConfigNode::parse("mode: ok", "test");
  auto plant = loader_.create_plant("throwing", PlantArgs{settings});
  ::unsetenv("GAINSCHED_PLUGIN_PATH");
  EXPECT_EQ(plant->states()[0].name, "x");
}

TEST_F(PluginLoaderTest, AddedDirectoriesComeFirst) {
  loader_.add_directory(kTestPluginDir);
  const auto directories = loader_.search_directories();
  ASSERT_FALSE(directories.empty());
  EXPECT_EQ(directories.front(), std::filesystem::path(kTestPluginDir));
}

TEST_F(PluginLoaderTest, DiscoverListsTheShippedPlugins) {
  const auto plugins = loader_.discover();
  const auto has = [&](PluginKind kind, const std::string& name) {
    for (const auto& p : plugins) {
      if (p.kind == kind && p.name == name)
        return !p.version.empty() && !p.file.empty();
    }
    return false;
  };
  EXPECT_TRUE(has(PluginKind::plant, "cstr"));
  EXPECT_TRUE(has(PluginKind::controller, "pid"));
  EXPECT_TRUE(has(PluginKind::optimizer, "random_search"));
  for (const auto& p : plugins)
    EXPECT_NE(p.name, "bad_abi") << "test plugins must stay out";
}

}  // namespace
}  // namespace gs
