// Plugin files that cannot be used do not take the tool down, a plugin that ends the process is
// named by the crash report, and every look-up failure caused by the experiment file exits 2.
// Most of it through the CLI, as a user meets it.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"
#include "gainsched/plugin_loader.hpp"
#include "test_folder.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kTestPlugins = GAINSCHED_TEST_PLUGIN_DIR;
const std::string kStaticThrowPlugins = GAINSCHED_STATIC_THROW_PLUGIN_DIR;

// The crash report replaces the sanitizers' own SEGV report in the CLI; a sanitized CLI is told
// to leave the signals to it (the options are ignored by an unsanitized one).
const std::string kSanitizerOptions =
    "ASAN_OPTIONS=handle_segv=0:handle_sigbus=0:handle_abort=0:handle_sigfpe=0:"
    "handle_sigill=0:allow_user_segv_handler=1:detect_leaks=0 ";

class PluginFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = gs::testing::cleared_test_folder("plugin-file-test");
    fs::create_directories(folder_ / "junk");
  }
  void TearDown() override { fs::remove_all(folder_); }

  // A copy of the first `bytes` bytes of a good plugin, named like a plant plugin.
  fs::path truncated_plugin(std::size_t bytes) const {
    std::ifstream in(kTestPlugins + "/gainsched-plant-misbehaving.so", std::ios::binary);
    std::string head(bytes, '\0');
    in.read(head.data(), static_cast<std::streamsize>(bytes));
    const fs::path file = folder_ / "junk" / "gainsched-plant-truncated.so";
    std::ofstream(file, std::ios::binary) << head;
    return file;
  }

  // An experiment on `plant` (with `settings`), written to the scratch folder.
  fs::path experiment(const std::string& plant, const std::string& settings = "{}",
                      const std::string& controller = "plugin: misbehaving_controller") const {
    const fs::path file = folder_ / "experiment.yaml";
    std::ofstream(file) << "name: files\nplugin_paths: [\"" << kTestPlugins << "\", \""
                        << (folder_ / "junk").string() << "\"]\nplant: {plugin: " << plant
                        << ", settings: " << settings << R"(}
integrator: {method: dopri5}
loop: {dt: 0.1, controlled: [x]}
scenarios: {s1: {steps: 10, setpoints: {x: 1.0}}}
controllers:
  p: {)" << controller << R"(}
simulate: {controller: p, scenario: s1}
)";
    return file;
  }

  // Runs the CLI; the status is 128 + the signal when a signal ended it.
  testing::CommandResult cli(const std::string& arguments, const std::string& environment = "") {
    auto result =
        testing::run_shell("cd '" + folder_.string() + "' && " + kSanitizerOptions + environment +
                           " '" + GAINSCHED_CLI + "' " + arguments + " 2>&1; echo \"status=$?\"");
    const auto at = result.output.rfind("status=");
    result.status = std::stoi(result.output.substr(at + 7));
    result.output.erase(at);
    return result;
  }

  fs::path folder_;
};

TEST_F(PluginFileTest, TheElfCheckNamesWhatIsWrongWithAFile) {
  const fs::path truncated = truncated_plugin(3000);
  std::ofstream(folder_ / "junk" / "gainsched-plant-junk.so") << "not a library\n";
  PluginLoader loader;
  loader.add_directory(folder_ / "junk");
  const PluginScan scan = loader.scan();
  EXPECT_TRUE(std::none_of(scan.plugins.begin(), scan.plugins.end(),
                           [](const PluginInfo& p) { return p.name == "truncated"; }));
  ASSERT_EQ(scan.unusable.size(), 2U);
  EXPECT_EQ(scan.unusable[0].file.filename(), "gainsched-plant-junk.so");
  EXPECT_EQ(scan.unusable[0].problem,
            "it is 14 bytes long, shorter than an ELF header (64 bytes): "
            "not a shared library, or a truncated copy");
  EXPECT_EQ(scan.unusable[1].file.filename(), "gainsched-plant-truncated.so");
  EXPECT_THAT(scan.unusable[1].problem, HasSubstr("it is 3000 bytes long, but its "));
  EXPECT_THAT(scan.unusable[1].problem, HasSubstr("(a truncated or partially copied file?)"));
  try {
    const auto settings = ConfigNode::parse("{}", "test");
    loader.create_plant("truncated", PlantArgs{settings});
    FAIL() << "a truncated plugin was loaded";
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'" + fs::canonical(truncated).string() +
                                    "' is not a usable plugin file: it is 3000 bytes long"));
  }
}

TEST_F(PluginFileTest, ATruncatedPluginIsListedAsUnusableAndTheListingGoesOn) {
  const fs::path truncated = truncated_plugin(3000);
  const auto listing =
      cli("plugins", "GAINSCHED_PLUGIN_PATH='" + (folder_ / "junk").string() + "'");
  EXPECT_EQ(listing.status, 0) << listing.output;
  EXPECT_THAT(listing.output, HasSubstr("\nunusable (skipped):\n  " + truncated.string() +
                                        ": it is 3000 bytes long, but its "));
  EXPECT_THAT(listing.output, HasSubstr("plant       first_order"));

  // A typo's "did you mean" scans the same folder.
  const auto typo = cli("validate '" + experiment("misbehavin").string() + "'");
  EXPECT_EQ(typo.status, 2) << typo.output;
  EXPECT_THAT(typo.output, HasSubstr("did you mean 'misbehaving'?"));

  const auto named = cli("validate '" + experiment("truncated").string() + "'");
  EXPECT_EQ(named.status, 2) << named.output;
  EXPECT_THAT(named.output, HasSubstr("plant.plugin: '" + fs::canonical(truncated).string() +
                                      "' is not a usable plugin file: it is 3000 bytes long"));
}

TEST_F(PluginFileTest, AThrowingStaticInitialiserIsListedAsUnusable) {
  PluginLoader loader;
  loader.add_directory(kStaticThrowPlugins);
  const PluginScan scan = loader.scan();
  ASSERT_EQ(scan.unusable.size(), 1U);
  EXPECT_EQ(scan.unusable[0].problem,
            "a static initialiser threw std::runtime_error (static init) while it was being "
            "loaded (a plugin must not throw before its factory is called)");

  const auto listing = cli("plugins", "GAINSCHED_PLUGIN_PATH='" + kStaticThrowPlugins + "'");
  EXPECT_EQ(listing.status, 0) << listing.output;
  EXPECT_THAT(listing.output, HasSubstr("gainsched-plant-static_throw.so: a static initialiser "
                                        "threw std::runtime_error (static init)"));
}

TEST_F(PluginFileTest, LoadingAThrowingStaticInitialiserNamesTheFile) {
  const auto result =
      cli("validate '" +
          experiment(kStaticThrowPlugins + "/gainsched-plant-static_throw.so").string() + "'");
  const std::string file = kStaticThrowPlugins + "/gainsched-plant-static_throw.so";
  // Whether the exception unwinds through dlopen() depends on the unwinder finding every frame of
  // the dynamic loader (it does in some builds of the same source, not in others): either the
  // loader catches it and the file is refused as bad input, or the process ends and both the
  // terminate handler and the crash report name the file. Never a bare `terminate`.
  if (result.status == 2) {
    EXPECT_THAT(result.output, HasSubstr("cannot load '" + file + "' as a plugin: static init"));
    return;
  }
  EXPECT_EQ(result.status, 128 + SIGABRT) << result.output;
  EXPECT_THAT(result.output, HasSubstr("error: plugin file '" + file +
                                       "': a static initialiser threw std::runtime_error (static "
                                       "init) while it was being loaded"));
  EXPECT_THAT(result.output, HasSubstr("gainsched: SIGABRT (abort) inside plugin file (" + file +
                                       "), in its static initialisers (being loaded)"));
}

TEST_F(PluginFileTest, LongNamesKeepTheListingAligned) {
  const auto listing = cli("plugins", "GAINSCHED_PLUGIN_PATH='" + kTestPlugins + "'");
  ASSERT_EQ(listing.status, 0) << listing.output;
  ASSERT_THAT(listing.output, HasSubstr("misbehaving_controller"));
  std::istringstream lines(listing.output);
  std::string header;
  std::getline(lines, header);
  const std::size_t name = header.find("NAME");
  const std::size_t file = header.find("FILE");
  ASSERT_NE(file, std::string::npos) << header;
  std::size_t rows = 0;
  for (std::string line; std::getline(lines, line) && !line.empty(); ++rows) {
    ASSERT_GT(line.size(), file) << line;
    EXPECT_EQ(line.substr(file - 2, 2), "  ") << line;
    EXPECT_EQ(line[file], '/') << line;
    EXPECT_NE(line[name], ' ') << line;
  }
  EXPECT_GT(rows, 10U);
}

TEST_F(PluginFileTest, APlantThatAbortsIsNamedByTheCrashReport) {
  const auto result = cli("simulate '" + experiment("misbehaving", "{fault: abort}").string() +
                          "' --noise off --out out");
  EXPECT_EQ(result.status, 128 + SIGABRT) << result.output;
  EXPECT_THAT(
      result.output,
      HasSubstr("gainsched: SIGABRT (abort) inside plant plugin 'misbehaving' (" + kTestPlugins +
                "/gainsched-plant-misbehaving.so), in derivatives() or jacobian(), "
                "scenario 's1', sub-episode 0, step 2\n"));
}

TEST_F(PluginFileTest, APlantThatDereferencesNullIsNamedByTheCrashReport) {
  const auto result = cli("simulate '" + experiment("misbehaving", "{fault: null_write}").string() +
                          "' --noise off --out out");
  EXPECT_EQ(result.status, 128 + SIGSEGV) << result.output;
  EXPECT_THAT(result.output, HasSubstr("gainsched: SIGSEGV (invalid memory access) inside plant "
                                       "plugin 'misbehaving' ("));
  EXPECT_THAT(result.output, HasSubstr("scenario 's1', sub-episode 0, step 2\n"));
}

TEST_F(PluginFileTest, AControllerThatAbortsIsNamedByTheCrashReport) {
  const auto result = cli(
      "simulate '" +
      experiment("misbehaving", "{}", "plugin: misbehaving_controller, settings: {fault: abort}")
          .string() +
      "' --noise off --out out");
  EXPECT_EQ(result.status, 128 + SIGABRT) << result.output;
  EXPECT_THAT(result.output, HasSubstr("gainsched: SIGABRT (abort) inside controller plugin "
                                       "'misbehaving_controller' ("));
  EXPECT_THAT(result.output, HasSubstr("), in compute(), scenario 's1', sub-episode 0, step 3\n"));
}

TEST_F(PluginFileTest, PlantExceptionsAtRunTimeNameThePlant) {
  const auto standard = cli("simulate '" + experiment("misbehaving", "{fault: throw}").string() +
                            "' --noise off --out out");
  EXPECT_EQ(standard.status, 1) << standard.output;
  EXPECT_THAT(standard.output, HasSubstr("error: plant plugin 'misbehaving' failed in scenario "
                                         "'s1', sub-episode 0, step 2: boom from derivatives\n"));
  const auto other = cli("simulate '" + experiment("misbehaving", "{fault: throw_int}").string() +
                         "' --noise off --out out --force");
  EXPECT_EQ(other.status, 1) << other.output;
  EXPECT_THAT(other.output, HasSubstr("error: plant plugin 'misbehaving' threw a non-standard "
                                      "exception (not derived from std::exception) in scenario "
                                      "'s1', sub-episode 0, step 2\n"));
  EXPECT_THAT(other.output, Not(HasSubstr("unknown error")));
}

TEST_F(PluginFileTest, EveryLookUpFailureCausedByTheExperimentExitsTwo) {
  const std::pair<std::string, std::string> cases[] = {
      {"misbehavin", "no plant plugin named 'misbehavin'; did you mean 'misbehaving'?"},
      {"./nope.so", "nope.so' does not exist"},
      {"pid", "'pid' is a controller plugin ("},
      {"bad_abi", "was built against gainsched ABI version"},
      {kTestPlugins + "/gainsched-not_a_plugin.so", "is not a gainsched plugin: it exports no"},
  };
  for (const auto& [plant, message] : cases) {
    const auto result = cli("validate '" + experiment(plant).string() + "'");
    EXPECT_EQ(result.status, 2) << plant << ": " << result.output;
    EXPECT_THAT(result.output, HasSubstr("plant.plugin: ")) << plant;
    EXPECT_THAT(result.output, HasSubstr(message)) << plant;
  }
}

}  // namespace
}  // namespace gs
