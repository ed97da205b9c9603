// The fmu plant: the shipped CSTR FMU (examples/fmu_plant/cstr) against the native cstr plant,
// the refusals of broken FMUs (tests/plants/fmu/models), FMU errors as integration failures,
// training on 1 and 2 threads, and the private unpack folder.

#include <dlfcn.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "test_folder.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::read_text;
using testing::run_shell;

const fs::path kSource = GAINSCHED_SOURCE_DIR;
const fs::path kTestFmus = GAINSCHED_TEST_FMU_DIR;
// Plant settings (YAML lines) of the CSTR as a Co-Simulation FMU, whose states are locals.
const std::string kCoSimulation = "    fmu: " + (kTestFmus / "co_simulation_only.fmu").string() +
                                  "\n    states: [Ca, Cb, Cc, T, V]\n";

// The contents the shipped cstr.fmu was packed from (binaries/linux64/cstr.so and its XML).
const fs::path kCstrContents = GAINSCHED_CSTR_FMU_CONTENTS;

// A zip archive written byte by byte, for archives no packer makes: forged sizes, malformed
// names, tens of thousands of entries.
class ZipWriter {
 public:
  // An entry: `data` stored as is (method 0), or as one stored deflate block (method 8), with
  // `declared_size` (default: the data's size) in its headers.
  void add(const std::string& name, const std::string& data, bool deflate = false,
           std::int64_t declared_size = -1) {
    std::string compressed = data;
    if (deflate) {
      const auto n = static_cast<std::uint16_t>(data.size());
      compressed = std::string(1, '\x01') + le16(n) + le16(static_cast<std::uint16_t>(~n)) + data;
    }
    const auto size = static_cast<std::uint32_t>(
        declared_size < 0 ? static_cast<std::int64_t>(data.size()) : declared_size);
    const std::uint32_t crc = crc32(data);
    const std::uint16_t method = deflate ? 8 : 0;
    const auto offset = static_cast<std::uint32_t>(body_.size());
    body_ += le32(0x04034b50) + le16(20) + le16(0) + le16(method) + le16(0) + le16(0x21) +
             le32(crc) + le32(static_cast<std::uint32_t>(compressed.size())) + le32(size) +
             le16(static_cast<std::uint16_t>(name.size())) + le16(0) + name + compressed;
    directory_ += le32(0x02014b50) + le16(20) + le16(20) + le16(0) + le16(method) + le16(0) +
                  le16(0x21) + le32(crc) + le32(static_cast<std::uint32_t>(compressed.size())) +
                  le32(size) + le16(static_cast<std::uint16_t>(name.size())) + le16(0) + le16(0) +
                  le16(0) + le16(0) + le32(0) + le32(offset) + name;
    ++entries_;
  }
  // The shipped CSTR's modelDescription.xml and binary.
  void add_cstr() {
    add("modelDescription.xml", read_text(kCstrContents / "modelDescription.xml"));
    add("binaries/linux64/cstr.so", read_text(kCstrContents / "binaries/linux64/cstr.so"));
  }
  void write(const fs::path& file) const {
    std::ofstream out(file, std::ios::binary);
    out << body_ << directory_ << le32(0x06054b50) << le16(0) << le16(0)
        << le16(static_cast<std::uint16_t>(entries_)) << le16(static_cast<std::uint16_t>(entries_))
        << le32(static_cast<std::uint32_t>(directory_.size()))
        << le32(static_cast<std::uint32_t>(body_.size())) << le16(0);
  }

 private:
  static std::string le16(std::uint16_t v) {
    return {static_cast<char>(v & 0xFF), static_cast<char>(v >> 8)};
  }
  static std::string le32(std::uint32_t v) {
    return le16(static_cast<std::uint16_t>(v & 0xFFFF)) + le16(static_cast<std::uint16_t>(v >> 16));
  }
  static std::uint32_t crc32(const std::string& data) {
    std::uint32_t crc = 0xFFFFFFFF;
    for (const char c : data) {
      crc ^= static_cast<unsigned char>(c);
      for (int k = 0; k < 8; ++k)
        crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return ~crc;
  }

  std::string body_, directory_;
  std::size_t entries_ = 0;
};

double noise_free_cost(const fs::path& file, const std::string& controller,
                       const std::string& scenario) {
  const auto experiment = Experiment::load(file);
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  experiment->create_controller(controller));
  return loop.run(experiment->scenario(scenario), 0, false).total_cost;
}

// The unpack folders of this process (gainsched-fmu-<pid>-*) in the temporary directory.
std::vector<fs::path> unpack_folders() {
  std::vector<fs::path> found;
  const std::string prefix = "gainsched-fmu-" + std::to_string(::getpid()) + "-";
  for (const auto& entry : fs::directory_iterator(fs::temp_directory_path())) {
    if (entry.path().filename().string().rfind(prefix, 0) == 0)
      found.push_back(entry.path());
  }
  return found;
}

class FmuPlant : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = gs::testing::fresh_test_folder("fmu-test"); }
  void TearDown() override { fs::remove_all(folder_); }

  // The FMU static PID experiment with `settings` (YAML lines under plant.settings) replacing its
  // plant settings' keys.
  fs::path experiment_with(const std::string& settings) const {
    const fs::path file = folder_ / "experiment.yaml";
    std::ofstream out(file);
    out << "include: " << (kSource / "examples/fmu_plant/static_pid.yaml").string() << "\n";
    if (!settings.empty())
      out << "plant:\n  settings:\n" << settings;
    return file;
  }

  // A short DE training of the static PID of an FMU experiment (by default the setpoint-tracking
  // one; `maxiter` generations of 2 x 6 candidates, 1 episode each), with `more` YAML (plant
  // settings, say).
  fs::path training_with(
      int maxiter, const std::string& more = "",
      const std::string& base = "examples/fmu_plant/setpoint_tracking.yaml") const {
    const fs::path file = folder_ / "training.yaml";
    std::ofstream out(file);
    out << "include: " << (kSource / base).string() << "\n" << more;
    out << "controllers:\n  static_pid:\n    training:\n      optimizer: de\n"
        << "      scenarios: [training]\n      settings: {popsize: 2, maxiter: " << maxiter
        << "}\n      episodes: 1\n";
    return file;
  }

  std::string refusal(const std::string& settings) const {
    try {
      Experiment::load(experiment_with(settings));
    } catch (const ConfigError& e) {
      return e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "expected a ConfigError, got: " << e.what();
      return "";
    }
    ADD_FAILURE() << "expected a ConfigError for settings:\n" << settings;
    return "";
  }

  std::string refusal_of_fmu(const std::string& name) const {
    return refusal("    fmu: " + (kTestFmus / (name + ".fmu")).string() + "\n");
  }

  fs::path folder_;
};

// Same integrator, same floating-point operations in cstr.c as in plants/cstr/cstr.cpp: the
// totals agree to 1e-9 relative (they are in fact equal).
TEST_F(FmuPlant, GivesTheNativeCstrsStaticPidCost) {
  const double native =
      noise_free_cost(kSource / "examples/cstr_paper/static_pid.yaml", "static_pid", "test");
  const double fmu =
      noise_free_cost(kSource / "examples/fmu_plant/static_pid.yaml", "static_pid", "test");
  EXPECT_NEAR(native, 1.8639924328, 1e-9);  // dp45 at 1.5e-8 (the paper preset's integrator)
  EXPECT_NEAR(fmu, native, 1e-9 * native);
}

TEST_F(FmuPlant, GivesTheNativeCstrsScoreForTheAuthorsCirlPolicy) {
  const double native = noise_free_cost(kSource / "examples/cstr_paper/cirl_disturbance.yaml",
                                        "cirl_dist", "test_disturbance");
  const double fmu = noise_free_cost(kSource / "examples/fmu_plant/cirl_disturbance.yaml",
                                     "cirl_dist", "test_disturbance");
  EXPECT_NEAR(native, 1.37774, 1e-5);
  EXPECT_NEAR(fmu, native, 1e-9 * native);
}

TEST_F(FmuPlant, DeclaresTheNativeCstrsVariablesFromTheXml) {
  const auto fmu = Experiment::load(kSource / "examples/fmu_plant/static_pid.yaml");
  const auto native = Experiment::load(kSource / "examples/cstr_paper/static_pid.yaml");
  const Plant& a = fmu->plant();
  const Plant& b = native->plant();
  EXPECT_EQ(a.time_unit(), "min");
  ASSERT_EQ(a.state_count(), b.state_count());
  for (std::size_t i = 0; i < a.state_count(); ++i) {
    EXPECT_EQ(a.states()[i].name, b.states()[i].name);
    EXPECT_EQ(a.states()[i].unit, b.states()[i].unit);
    EXPECT_EQ(a.states()[i].initial, b.states()[i].initial);
    EXPECT_EQ(a.states()[i].lower, b.states()[i].lower);
  }
  ASSERT_EQ(a.input_count(), 2u);
  EXPECT_EQ(a.inputs()[0].name, "Tc");
  EXPECT_EQ(a.inputs()[0].lower, 290.0);
  EXPECT_EQ(a.inputs()[0].upper, 450.0);
  EXPECT_EQ(a.inputs()[0].nominal, 302.0);
  EXPECT_EQ(a.inputs()[1].unit, "m3/min");
  ASSERT_EQ(a.disturbance_count(), 1u);
  EXPECT_EQ(a.disturbances()[0].name, "Caf");
  EXPECT_EQ(a.default_parameters(), b.default_parameters());
  EXPECT_TRUE(a.has_jacobian());
  EXPECT_TRUE(a.has_input_jacobian());
}

// `derivative` (jacobian or input_jacobian, `entries` values) of the FMU plant and of the native
// cstr at one point away from the defaults, entry by entry.
void expect_native_derivative(void (Plant::*derivative)(double, std::span<const double>,
                                                        const PlantInputs&, std::span<double>)
                                  const,
                              std::size_t entries) {
  const auto fmu = Experiment::load(kSource / "examples/fmu_plant/static_pid.yaml");
  const auto native = Experiment::load(kSource / "examples/cstr_paper/static_pid.yaml");
  const std::vector<double> x{0.7, 0.2, 0.1, 335.0, 101.0};
  const std::vector<double> u{310.0, 101.0}, d{1.1};
  const auto p = native->plant().default_parameters();
  std::vector<double> from_fmu(entries), from_native(entries);
  (fmu->plant().*derivative)(0.0, x, {u, d, p}, from_fmu);
  (native->plant().*derivative)(0.0, x, {u, d, p}, from_native);
  for (std::size_t k = 0; k < entries; ++k)
    EXPECT_NEAR(from_fmu[k], from_native[k], 1e-12 * std::max(1.0, std::abs(from_native[k])))
        << "entry " << k;
}

TEST_F(FmuPlant, JacobianByDirectionalDerivativesIsTheNativeOne) {
  expect_native_derivative(&Plant::jacobian, 25);
}

TEST_F(FmuPlant, InputJacobianByDirectionalDerivativesIsTheNativeOne) {
  expect_native_derivative(&Plant::input_jacobian, 10);
}

TEST_F(FmuPlant, ParametersFromTheExperimentReachTheFmu) {
  const auto experiment = Experiment::load(experiment_with(""));
  const Plant& plant = experiment->plant();
  const std::vector<double> x = plant.default_initial_state();
  const std::vector<double> u = plant.nominal_inputs(), d = plant.nominal_disturbances();
  std::vector<double> p = plant.default_parameters();
  std::vector<double> rates(5);
  plant.derivatives(0.0, x, {u, d, p}, rates);
  EXPECT_EQ(rates[4], 0.0);  // dV/dt = Fin - Fout = 100 - 100
  p[plant.parameter_index("Fout")] = 98.0;
  plant.derivatives(0.0, x, {u, d, p}, rates);
  EXPECT_EQ(rates[4], 2.0);
}

TEST_F(FmuPlant, StatesCanBeReordered) {
  const auto experiment = Experiment::load(experiment_with("    states: [V, T, Cc, Cb, Ca]\n"));
  const Plant& plant = experiment->plant();
  EXPECT_EQ(plant.states()[0].name, "V");
  const std::vector<double> x{102.0, 327.0, 0.0, 0.0, 0.8};
  const std::vector<double> u{302.0, 101.0}, d{1.0};
  const auto p = plant.default_parameters();
  std::vector<double> rates(5);
  plant.derivatives(0.0, x, {u, d, p}, rates);
  EXPECT_EQ(rates[0], 1.0);  // dV/dt = 101 - 100

  // Rows and columns of the Jacobian follow the plant's order: entry (i, k) is the native
  // plant's (4 - i, 4 - k).
  const auto native = Experiment::load(kSource / "examples/cstr_paper/static_pid.yaml");
  const std::vector<double> native_x(x.rbegin(), x.rend());
  std::vector<double> reordered(25), expected(25);
  plant.jacobian(0.0, x, {u, d, p}, reordered);
  native->plant().jacobian(0.0, native_x, {u, d, p}, expected);
  for (std::size_t i = 0; i < 5; ++i) {
    for (std::size_t k = 0; k < 5; ++k)
      EXPECT_EQ(reordered[i + 5 * k], expected[(4 - i) + 5 * (4 - k)]) << i << ", " << k;
  }
}

TEST_F(FmuPlant, RefusesAMissingFile) {
  const std::string message = refusal("    fmu: nowhere.fmu\n");
  EXPECT_THAT(message, HasSubstr("plant.settings.fmu: FMU '"));
  EXPECT_THAT(message, HasSubstr("nowhere.fmu' does not exist"));
}

TEST_F(FmuPlant, RefusesAFileThatIsNoZip) {
  EXPECT_THAT(refusal_of_fmu("not_a_zip"),
              HasSubstr("not_a_zip.fmu' is not a readable zip archive (Not a zip archive)"));
}

TEST_F(FmuPlant, RefusesAZipWithoutModelDescription) {
  EXPECT_THAT(refusal_of_fmu("no_model_description"),
              HasSubstr("no_model_description.fmu' holds no modelDescription.xml at its top "
                        "level: it is not an FMU"));
}

TEST_F(FmuPlant, RefusesAnotherFmiVersion) {
  EXPECT_THAT(refusal_of_fmu("wrong_fmi_version"),
              HasSubstr("wrong_fmi_version.fmu': fmiVersion is '3.0', expected '2.0'"));
}

TEST_F(FmuPlant, RefusesAGuidTheBinaryDoesNotKnow) {
  const std::string message = refusal_of_fmu("guid_mismatch");
  EXPECT_THAT(message, HasSubstr("guid_mismatch.fmu': fmi2Instantiate returned no instance "
                                 "(Model Exchange, GUID '{8c4e810f-3df3-4a00-8276-176fa3c9f000}' "
                                 "from its modelDescription.xml)"));
  EXPECT_THAT(message, HasSubstr("the FMU said: 'GUID mismatch: this binary is "
                                 "{00000000-0000-0000-0000-000000000000}'"));
}

TEST_F(FmuPlant, RefusesAnFmuWithoutABinaryForThisPlatform) {
  EXPECT_THAT(refusal_of_fmu("windows_only"),
              HasSubstr("windows_only.fmu' has no binary for this platform: expected "
                        "'binaries/linux64/cstr.so' (modelIdentifier 'cstr'), the archive holds: "
                        "binaries/win64/cstr.so"));
}

TEST_F(FmuPlant, RefusesAMappedNameTheFmuLacks) {
  const std::string message = refusal("    inputs: [Tc, Fin]\n    disturbances: [Cafx]\n");
  EXPECT_THAT(message, HasSubstr("plant.settings.disturbances[0]: FMU '"));
  EXPECT_THAT(message, HasSubstr("cstr.fmu' has no Real variable 'Cafx' (did you mean 'Caf'?)"));
  EXPECT_THAT(refusal("    inputs: [Tc, Ca]\n"),
              HasSubstr("variable 'Ca' has causality 'local' and variability 'continuous', "
                        "expected causality 'input'"));
  EXPECT_THAT(refusal("    states: [Ca, Cb, Cc, T, Tc]\n"),
              HasSubstr("plant.settings.states[4]: FMU '"));
}

TEST_F(FmuPlant, RefusesANullInstance) {
  EXPECT_THAT(refusal_of_fmu("null_instance"),
              HasSubstr("fmi2Instantiate returned no instance (Model Exchange, GUID "
                        "'{8c4e810f-3df3-4a00-8276-176fa3c9f000}' from its modelDescription.xml); "
                        "the FMU said: 'this test FMU never instantiates'"));
}

TEST_F(FmuPlant, RefusesAMissingInterfaceAndEvents) {
  EXPECT_THAT(refusal("    fmu: " + (kTestFmus / "co_simulation_only.fmu").string() +
                      "\n    interface: model_exchange\n"),
              HasSubstr("plant.settings.interface: FMU '" +
                        (kTestFmus / "co_simulation_only.fmu").string() +
                        "' has no <ModelExchange> interface (it has Co-Simulation only)"));
  EXPECT_THAT(refusal_of_fmu("co_simulation_only"),
              HasSubstr("Co-Simulation FMU '" + (kTestFmus / "co_simulation_only.fmu").string() +
                        "' has no Real outputs: give the variables that are the plant's states "
                        "in `states:`"));
  EXPECT_THAT(refusal_of_fmu("with_events"),
              HasSubstr("with_events.fmu' declares 2 event indicator(s): state and time events "
                        "are not supported in Model Exchange"));
}

// The same model through fmi2DoStep (classical Runge-Kutta, 200 steps per control interval,
// examples/fmu_plant/cstr/cstr.c): within 1e-8 of the native total (it is 3.2e-9 away).
TEST_F(FmuPlant, CoSimulationGivesTheNativeCostToItsSolversAccuracy) {
  const double native =
      noise_free_cost(kSource / "examples/cstr_paper/static_pid.yaml", "static_pid", "test");
  const double co_simulation =
      noise_free_cost(experiment_with(kCoSimulation), "static_pid", "test");
  EXPECT_NEAR(co_simulation, native, 1e-8 * native);
  EXPECT_NE(co_simulation, native);  // it is another solver's result
}

TEST_F(FmuPlant, CoSimulationRefusesWhatNeedsDerivativesOrASettableState) {
  const fs::path file = experiment_with(kCoSimulation);
  const auto experiment = Experiment::load(file);
  EXPECT_FALSE(experiment->plant().has_jacobian());
  auto result = run_shell(std::string(GAINSCHED_CLI) + " analyze rga " + file.string() + " --out " +
                          (folder_ / "rga").string());
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output,
              HasSubstr("steady states need the plant's derivatives (dx/dt = 0 is how a steady "
                        "state is recognised), and this plant has none: the fmu plant runs '" +
                        (kTestFmus / "co_simulation_only.fmu").string() +
                        "' as an FMI 2.0 Co-Simulation FMU, which brings its own solver and gives "
                        "no derivatives"));
  // The paper preset's noisy measurement replaces the state, which lives inside the FMU.
  result = run_shell(std::string(GAINSCHED_CLI) + " simulate " + file.string() + " --out " +
                     (folder_ / "noisy").string());
  EXPECT_EQ(result.status, 1) << result.output;
  EXPECT_THAT(result.output,
              HasSubstr("scenario 'test', sub-episode 0, step 1: Co-Simulation FMU"));
  EXPECT_THAT(result.output, HasSubstr("its state cannot be set, and the state was changed after "
                                       "the last interval"));
}

// One FMI Co-Simulation instance per ClosedLoop (per worker): 2 threads train as 1.
TEST_F(FmuPlant, CoSimulationTrainingOnTwoThreadsIsBitwiseOneThread) {
  // The static PID experiment: setpoint_tracking.yaml's nmpc controllers refuse a plant without
  // derivatives.
  const fs::path file = training_with(
      2, "plant:\n  settings:\n" + kCoSimulation + "loop: {noise: {enters_state: false}}\n",
      "examples/fmu_plant/static_pid.yaml");
  std::string outputs[2];
  for (int threads : {1, 2}) {
    const fs::path out = folder_ / ("threads" + std::to_string(threads));
    const auto result = run_shell(std::string(GAINSCHED_CLI) + " train " + file.string() +
                                  " --controller static_pid --seed 3 --threads " +
                                  std::to_string(threads) + " --out " + out.string());
    ASSERT_EQ(result.status, 0) << result.output;
    EXPECT_THAT(result.output, ::testing::Not(HasSubstr("failed evaluations")));
    outputs[threads - 1] = read_text(out / "policy.json") + read_text(out / "learning_curve.csv");
  }
  EXPECT_FALSE(outputs[0].empty());
  EXPECT_EQ(outputs[0], outputs[1]);
}

TEST_F(FmuPlant, WithoutDirectionalDerivativesHasNoJacobian) {
  const auto experiment = Experiment::load(experiment_with(
      "    fmu: " + (kTestFmus / "no_directional_derivatives.fmu").string() + "\n"));
  EXPECT_FALSE(experiment->plant().has_jacobian());
  EXPECT_FALSE(experiment->plant().has_input_jacobian());
}

// fmi2Error from fmi2GetDerivatives becomes non-finite derivatives, which the integrator refuses
// as for any plant; the FMU's own message goes to stderr.
TEST_F(FmuPlant, AnFmuErrorIsAnIntegrationFailure) {
  const fs::path file =
      experiment_with("    fmu: " + (kTestFmus / "derivative_error.fmu").string() + "\n");
  const auto result = run_shell(std::string(GAINSCHED_CLI) + " simulate " + file.string() +
                                " --noise off --out " + (folder_ / "out").string());
  EXPECT_EQ(result.status, 1) << result.output;
  EXPECT_THAT(result.output, HasSubstr("Error: logStatusError: the reactor temperature left the "
                                       "model's range"));
  EXPECT_THAT(result.output, HasSubstr("dp45"));
}

// In training, an evaluation whose FMU fails is penalised and counted as any integration failure;
// the FMU's messages go to stderr, a few per instance, never to stdout.
TEST_F(FmuPlant, FmuErrorsInTrainingAreCountedFailures) {
  const fs::path file = training_with(
      1, "plant: {settings: {fmu: " + (kTestFmus / "derivative_error.fmu").string() + "}}\n");
  const fs::path out = folder_ / "out";
  // A subshell: run_shell joins stderr to stdout after the command.
  std::string command = std::string(GAINSCHED_CLI) + " train " + file.string() +
                        " --controller static_pid --threads 2 --out " + out.string() + " 2>" +
                        (folder_ / "stderr.txt").string();
  command.insert(0, 1, '(');
  command.push_back(')');
  const auto result = run_shell(command);
  ASSERT_EQ(result.status, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("after 24 evaluations"));
  EXPECT_THAT(result.output, HasSubstr("15 failed evaluations"));
  EXPECT_THAT(result.output, ::testing::Not(HasSubstr("logStatusError")));
  const auto summary = nlohmann::json::parse(read_text(out / "summary.json"));
  EXPECT_EQ(summary["failed_evaluations"].get<int>(), 15);
  const std::string log = read_text(folder_ / "stderr.txt");
  EXPECT_THAT(log, HasSubstr("the reactor temperature left the model's range (further messages "
                             "of this instance are not shown)"));
}

TEST_F(FmuPlant, UnpacksIntoAFolderRemovedWithThePlant) {
  EXPECT_TRUE(unpack_folders().empty());
  {
    const auto experiment = Experiment::load(kSource / "examples/fmu_plant/static_pid.yaml");
    const auto folders = unpack_folders();
    ASSERT_EQ(folders.size(), 1u);
    EXPECT_EQ(fs::status(folders[0]).permissions(), fs::perms::owner_all);
    EXPECT_TRUE(fs::exists(folders[0] / "binaries/linux64/cstr.so"));
  }
  EXPECT_TRUE(unpack_folders().empty());
  refusal_of_fmu("null_instance");  // refused after unpacking: the folder goes too
  EXPECT_TRUE(unpack_folders().empty());
}

// Case 06 of issue 23: an attribute that is no unsigned integer was read as 0 (the value
// reference of a state, say), giving plausible wrong runs.
TEST_F(FmuPlant, RefusesIntegerAttributesThatAreNoUnsignedIntegers) {
  EXPECT_THAT(refusal_of_fmu("no_value_reference"),
              HasSubstr("no_value_reference.fmu': modelDescription.xml: variable 'Tc' has no "
                        "valueReference attribute, which FMI 2.0 requires"));
  EXPECT_THAT(refusal_of_fmu("negative_value_reference"),
              HasSubstr("negative_value_reference.fmu': modelDescription.xml: variable 'Tc': "
                        "valueReference=\"-1\" is not an unsigned integer (0 to 4294967295)"));
  EXPECT_THAT(refusal_of_fmu("text_value_reference"),
              HasSubstr("variable 'Tc': valueReference=\"two\" is not an unsigned integer"));
  EXPECT_THAT(refusal_of_fmu("text_event_indicators"),
              HasSubstr("text_event_indicators.fmu': modelDescription.xml: <fmiModelDescription>: "
                        "numberOfEventIndicators=\"two\" is not an unsigned integer"));
  EXPECT_THAT(refusal_of_fmu("negative_event_indicators"),
              HasSubstr("numberOfEventIndicators=\"-1\" is not an unsigned integer"));
  EXPECT_THAT(refusal_of_fmu("text_derivative"),
              HasSubstr("variable 'der(Ca)': derivative=\"one\" is not an unsigned integer"));
  const std::string message = refusal_of_fmu("no_value_reference");
  EXPECT_THAT(message, HasSubstr("plant.settings.fmu: FMU '"));
  // Real attributes: decimal numbers (or the schema's INF, -INF), not what strtod also reads.
  EXPECT_THAT(refusal_of_fmu("nan_start"),
              HasSubstr("variable 'T': start=\"NaN\" is not a number: expected a decimal number "
                        "(or INF or -INF)"));
  EXPECT_THAT(refusal_of_fmu("hex_start"),
              HasSubstr("variable 'T': start=\"0x147\" is not a number"));
}

// Case 08: a modelIdentifier that is a path loaded a library from anywhere, even in validate.
TEST_F(FmuPlant, RefusesAModelIdentifierThatIsNoCIdentifier) {
  EXPECT_THAT(refusal_of_fmu("model_identifier_up"),
              HasSubstr("model_identifier_up.fmu': modelDescription.xml: <ModelExchange> "
                        "modelIdentifier=\"../../../../../../tmp/cstr\" is not a C identifier "
                        "(letters, digits and '_', not starting with a digit), as FMI 2.0 "
                        "requires"));
  EXPECT_THAT(refusal_of_fmu("model_identifier_absolute"),
              HasSubstr("modelIdentifier=\"/tmp/cstr\" is not a C identifier"));
  const auto result = run_shell(
      std::string(GAINSCHED_CLI) + " validate " +
      experiment_with("    fmu: " + (kTestFmus / "model_identifier_absolute.fmu").string() + "\n")
          .string());
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("plant.settings.fmu: FMU '"));
}

// Case 15: malformed contents are the plant's ConfigError at plant.settings.fmu, naming the
// entries (never the private unpack folder), not "its factory threw".
TEST_F(FmuPlant, RefusesMalformedArchiveContentsNamingTheEntries) {
  const auto refused = [&](const ZipWriter& zip, const std::string& name) {
    const fs::path file = folder_ / (name + ".fmu");
    zip.write(file);
    const std::string message = refusal("    fmu: " + file.string() + "\n");
    EXPECT_THAT(message, HasSubstr("plant.settings.fmu: FMU '" + file.string() + "': entry '"));
    // Never the private unpack folder, $TMPDIR/gainsched-fmu-<pid>-XXXXXX.
    EXPECT_THAT(message, ::testing::Not(HasSubstr("gainsched-fmu-" + std::to_string(::getpid()))));
    return message;
  };
  ZipWriter file_then_folder;
  file_then_folder.add_cstr();
  file_then_folder.add("x", "a file");
  file_then_folder.add("x/y", "a file in folder x");
  EXPECT_THAT(refused(file_then_folder, "file_then_folder"),
              HasSubstr("entry 'x' is a file, but entry 'x/y' needs 'x' to be a folder: the "
                        "archive is malformed"));
  ZipWriter folder_named_like_file;
  folder_named_like_file.add_cstr();
  folder_named_like_file.add("modelDescription.xml/", "");
  EXPECT_THAT(refused(folder_named_like_file, "folder_named_like_file"),
              HasSubstr("entry 'modelDescription.xml' is a file, but entry "
                        "'modelDescription.xml/' needs 'modelDescription.xml' to be a folder"));
  ZipWriter twice;
  twice.add_cstr();
  twice.add("resources/a.txt", "1");
  twice.add("resources/./a.txt", "2");
  EXPECT_THAT(refused(twice, "twice"), HasSubstr("entry 'resources/./a.txt' appears twice"));
  EXPECT_THAT(refusal_of_fmu("state_twice"),
              HasSubstr("state_twice.fmu': modelDescription.xml: ModelStructure/Derivatives lists "
                        "ScalarVariable 6 ('der(Ca)') twice"));
  // Two variables of one name (FMI 2.0 requires unique names; lookups go through a name index).
  std::string xml = read_text(kCstrContents / "modelDescription.xml");
  xml.replace(xml.find("name=\"Cb\""), 9, "name=\"Ca\"");
  ZipWriter same_names;
  same_names.add("modelDescription.xml", xml);
  same_names.add("binaries/linux64/cstr.so", read_text(kCstrContents / "binaries/linux64/cstr.so"));
  same_names.write(folder_ / "same_names.fmu");
  EXPECT_THAT(refusal("    fmu: " + (folder_ / "same_names.fmu").string() + "\n"),
              HasSubstr("same_names.fmu': modelDescription.xml: two ScalarVariables are named "
                        "'Ca'"));
  const auto result =
      run_shell(std::string(GAINSCHED_CLI) + " validate " +
                experiment_with("    fmu: " + (folder_ / "twice.fmu").string() + "\n").string());
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output, ::testing::Not(HasSubstr("factory threw")));
  EXPECT_TRUE(unpack_folders().empty());
}

// Case 05: a zip bomb. The central directory's sizes and count are checked before anything is
// unpacked, and the bytes written are bounded by what it declares.
TEST_F(FmuPlant, RefusesAnArchiveBeyondTheUnpackLimits) {
  static_assert(limits::fmu_unpacked_bytes == 1073741824);
  ZipWriter bomb;
  bomb.add_cstr();
  // 4 GiB declared: refused from the directory, nothing is inflated.
  bomb.add("resources/zeros.bin", std::string(1000, '\0'), true, 0xFFFFFFF0);
  const fs::path file = folder_ / "bomb.fmu";
  bomb.write(file);
  EXPECT_THAT(refusal("    fmu: " + file.string() + "\n"),
              HasSubstr("bomb.fmu': entry 'resources/zeros.bin' (4294967280 bytes unpacked, as "
                        "the archive declares) brings the FMU beyond the limit of 1073741824 "
                        "bytes unpacked in all (limits::fmu_unpacked_bytes): it is refused before "
                        "anything is unpacked"));

  ZipWriter ratio;
  ratio.add_cstr();
  // 2,000,000 bytes declared from 1005 compressed: refused as a bomb, far below the limit.
  ratio.add("resources/zeros.bin", std::string(1000, '\0'), true, 2000000);
  ratio.write(file);
  EXPECT_THAT(refusal("    fmu: " + file.string() + "\n"),
              HasSubstr("bomb.fmu': entry 'resources/zeros.bin' inflates from 1005 to 2000000 "
                        "bytes, more than 100 times (limits::fmu_inflation_ratio, for entries "
                        "above 1048576 bytes): a zip bomb is refused before anything is "
                        "unpacked"));

  ZipWriter liar;
  liar.add_cstr();
  // 10 bytes declared, 1000 inflated.
  liar.add("resources/table.bin", std::string(1000, 'x'), true, 10);
  liar.write(file);
  EXPECT_THAT(refusal("    fmu: " + file.string() + "\n"),
              HasSubstr("bomb.fmu': entry 'resources/table.bin' unpacks to more than the 10 bytes "
                        "the archive declares for it: the archive is damaged or forged"));

  ZipWriter crowded;
  crowded.add_cstr();
  for (std::size_t i = 0; i < limits::fmu_entries; ++i)
    crowded.add("resources/" + std::to_string(i), "");
  crowded.write(file);
  EXPECT_THAT(refusal("    fmu: " + file.string() + "\n"),
              HasSubstr("bomb.fmu' holds 50002 entries, more than the limit of 50000 "
                        "(limits::fmu_entries): it is refused before anything is unpacked"));
  EXPECT_TRUE(unpack_folders().empty());
}

// Case 24: a folder, a FIFO or a device was reported missing.
TEST_F(FmuPlant, RefusesAFolderFifoOrDevice) {
  fs::create_directories(folder_ / "unpacked_fmu");
  ASSERT_EQ(::mkfifo((folder_ / "fifo.fmu").c_str(), 0600), 0);
  EXPECT_THAT(refusal("    fmu: " + (folder_ / "unpacked_fmu").string() + "\n"),
              HasSubstr("unpacked_fmu' is a folder (give the .fmu file itself)"));
  EXPECT_THAT(refusal("    fmu: " + (folder_ / "fifo.fmu").string() + "\n"),
              HasSubstr("fifo.fmu' is not a regular file (an FMU is a .fmu zip archive)"));
  EXPECT_THAT(refusal("    fmu: /dev/zero\n"),
              HasSubstr("plant.settings.fmu: FMU '/dev/zero' is not a regular file"));
}

// Case 07: NaN outputs of fmi2DoStep are an integration failure, as the Model Exchange path's
// non-finite derivatives: simulate exits 1, training counts failed evaluations.
TEST_F(FmuPlant, CoSimulationNanOutputsAreAnIntegrationFailure) {
  const std::string settings = "    fmu: " + (kTestFmus / "co_simulation_nan.fmu").string() +
                               "\n    states: [Ca, Cb, Cc, T, V]\n";
  const fs::path file = experiment_with(settings);
  auto result = run_shell(std::string(GAINSCHED_CLI) + " simulate " + file.string() +
                          " --noise off --out " + (folder_ / "sim").string());
  EXPECT_EQ(result.status, 1) << result.output;
  EXPECT_THAT(result.output, HasSubstr("co_simulation_nan.fmu' at t = "));
  EXPECT_THAT(result.output,
              HasSubstr("after fmi2DoStep its output 'Ca' (the plant's state) is nan, not a "
                        "finite number"));
  EXPECT_THAT(result.output, ::testing::Not(HasSubstr("total cost nan")));
  const fs::path training = training_with(
      1, "plant:\n  settings:\n" + settings + "loop: {noise: {enters_state: false}}\n",
      "examples/fmu_plant/static_pid.yaml");
  result = run_shell(std::string(GAINSCHED_CLI) + " train " + training.string() +
                     " --controller static_pid --threads 2 --out " + (folder_ / "tr").string());
  EXPECT_THAT(result.output, HasSubstr("24 failed evaluations")) << result.output;
  EXPECT_THAT(result.output, ::testing::Not(HasSubstr("nan")));
}

// Case 25: a crash in fmi2DoStep is reported in the plant's own solver step, not derivatives();
// case 14: the crash report removes the unpack folder.
TEST_F(FmuPlant, ACrashInDoStepNamesTheStepAndRemovesTheUnpackFolder) {
  const fs::path tmp = folder_ / "tmp";
  fs::create_directories(tmp);
  const fs::path file =
      experiment_with("    fmu: " + (kTestFmus / "co_simulation_crash.fmu").string() +
                      "\n    states: [Ca, Cb, Cc, T, V]\n");
  const auto result =
      run_shell("(TMPDIR=" + tmp.string() + " " + GAINSCHED_CLI + " simulate " + file.string() +
                " --noise off --out " + (folder_ / "o").string() + ") 2>&1; echo \"status $?\"");
  EXPECT_THAT(result.output, HasSubstr("gainsched: SIGSEGV (invalid memory access) inside plant "
                                       "plugin 'fmu'"));
  EXPECT_THAT(result.output, HasSubstr("in its own solver's step (own_integrator()->advance(), a "
                                       "Co-Simulation FMU's fmi2DoStep), scenario 'test', "
                                       "sub-episode 0, step 1"));
  EXPECT_THAT(result.output, HasSubstr("status 139"));
  EXPECT_TRUE(fs::is_empty(tmp)) << fs::directory_iterator(tmp)->path();
}

// Case 14: SIGINT, SIGTERM and SIGHUP remove the unpack folder on the way out (the CLI's stop
// handler), with the signal's exit status.
TEST_F(FmuPlant, StopSignalsRemoveTheUnpackFolder) {
  const fs::path file = training_with(100000);
  for (const std::string signal : {"INT", "TERM", "HUP"}) {
    const fs::path tmp = folder_ / ("tmp" + signal);
    fs::create_directories(tmp);
    // The folder exists once the experiment is loaded; the handler is installed before.
    const std::string script =
        "TMPDIR=" + tmp.string() + " " + GAINSCHED_CLI + " train " + file.string() +
        " --controller static_pid --threads 1 --out " + (folder_ / ("o" + signal)).string() + " >" +
        (folder_ / "log").string() + " 2>&1 & pid=$!; for i in $(seq 1 400); do ls " +
        tmp.string() + " | grep -q gainsched-fmu- && break; sleep 0.05; done; sleep 0.2; kill -" +
        signal + " $pid; wait $pid; echo \"status $?\"; ls " + tmp.string() + " | wc -l";
    const auto result = run_shell("bash -c '" + script + "'");
    const int number = signal == "INT" ? 2 : signal == "TERM" ? 15 : 1;
    EXPECT_THAT(result.output, HasSubstr("status " + std::to_string(128 + number) + "\n0\n"))
        << signal << ": " << result.output << read_text(folder_ / "log");
  }
}

// Case 28: fmuResourceLocation is a percent-encoded file URI: an FMU that decodes it finds its
// folder under a TMPDIR with '%', '#', '?' and a space.
TEST_F(FmuPlant, TheResourceLocationIsAPercentEncodedUri) {
  const fs::path tmp = folder_ / "tmp%41 #?x";
  fs::create_directories(tmp);
  const char* saved = std::getenv("TMPDIR");
  const std::string previous = saved ? saved : "";
  ::setenv("TMPDIR", tmp.c_str(), 1);
  std::string failure;
  try {
    const auto experiment = Experiment::load(
        experiment_with("    fmu: " + (kTestFmus / "reads_resource_uri.fmu").string() + "\n"));
    EXPECT_EQ(experiment->plant().state_count(), 5u);
  } catch (const std::exception& e) {
    failure = e.what();
  }
  if (saved)
    ::setenv("TMPDIR", previous.c_str(), 1);
  else
    ::unsetenv("TMPDIR");
  EXPECT_EQ(failure, "");
}

// Case 20: loading was quadratic in the parameters; 50,000 of them load, each one found, in
// order, with its start value.
TEST_F(FmuPlant, LoadsFiftyThousandParameters) {
  std::string xml = read_text(kCstrContents / "modelDescription.xml");
  std::string more;
  for (int i = 0; i < 50000; ++i) {
    more += "<ScalarVariable name=\"p" + std::to_string(i) + "\" valueReference=\"" +
            std::to_string(1000 + i) +
            "\" causality=\"parameter\" variability=\"fixed\"><Real start=\"" + std::to_string(i) +
            "\"/></ScalarVariable>\n";
  }
  xml.insert(xml.find("</ModelVariables>"), more);
  ZipWriter zip;
  zip.add("modelDescription.xml", xml);
  zip.add("binaries/linux64/cstr.so",
          read_text(fs::path(GAINSCHED_TEST_FMU_MODELS_DIR) /
                    "extra_parameters_fmu_contents/binaries/linux64/cstr.so"));
  zip.write(folder_ / "many_parameters.fmu");
  const auto experiment = Experiment::load(
      experiment_with("    fmu: " + (folder_ / "many_parameters.fmu").string() + "\n"));
  const Plant& plant = experiment->plant();
  ASSERT_EQ(plant.parameter_count(), 11u + 50000u);
  EXPECT_EQ(plant.parameters()[11].name, "p0");
  EXPECT_EQ(plant.parameters()[11 + 49999].name, "p49999");
  EXPECT_EQ(plant.default_parameters()[11 + 12345], 12345.0);
  EXPECT_EQ(plant.parameter_index("p40000"), 11u + 40000u);
}

// The refusals of Model Exchange say when the FMU's Co-Simulation interface would load it.
TEST_F(FmuPlant, ModelExchangeRefusalsPointToCoSimulation) {
  EXPECT_THAT(refusal_of_fmu("events_and_co_simulation"),
              HasSubstr("events_and_co_simulation.fmu' declares 2 event indicator(s): state and "
                        "time events are not supported in Model Exchange (gainsched integrates "
                        "over each control interval without stopping at events); the FMU also "
                        "has a Co-Simulation interface, which would load it: "
                        "plant.settings.interface: co_simulation"));
  EXPECT_THAT(refusal_of_fmu("no_states_and_co_simulation"),
              HasSubstr("no_states_and_co_simulation.fmu' has no continuous states, which Model "
                        "Exchange needs; the FMU also has a Co-Simulation interface, which would "
                        "load it: plant.settings.interface: co_simulation"));
  EXPECT_THAT(refusal_of_fmu("with_events"),
              HasSubstr("; the FMU has no Co-Simulation interface, which would handle them "
                        "itself"));
}

// Every function of the FMI 2.0 API (fmi2Functions.h) is exported by the built binaries, as
// other importers (the Reference FMUs' fmusim) require.
TEST(FmuBinaries, ExportEveryFmi2Function) {
  const std::array<const char*, 44> functions = {"fmi2GetTypesPlatform",
                                                 "fmi2GetVersion",
                                                 "fmi2SetDebugLogging",
                                                 "fmi2Instantiate",
                                                 "fmi2FreeInstance",
                                                 "fmi2SetupExperiment",
                                                 "fmi2EnterInitializationMode",
                                                 "fmi2ExitInitializationMode",
                                                 "fmi2Terminate",
                                                 "fmi2Reset",
                                                 "fmi2GetReal",
                                                 "fmi2GetInteger",
                                                 "fmi2GetBoolean",
                                                 "fmi2GetString",
                                                 "fmi2SetReal",
                                                 "fmi2SetInteger",
                                                 "fmi2SetBoolean",
                                                 "fmi2SetString",
                                                 "fmi2GetFMUstate",
                                                 "fmi2SetFMUstate",
                                                 "fmi2FreeFMUstate",
                                                 "fmi2SerializedFMUstateSize",
                                                 "fmi2SerializeFMUstate",
                                                 "fmi2DeSerializeFMUstate",
                                                 "fmi2GetDirectionalDerivative",
                                                 "fmi2EnterEventMode",
                                                 "fmi2NewDiscreteStates",
                                                 "fmi2EnterContinuousTimeMode",
                                                 "fmi2CompletedIntegratorStep",
                                                 "fmi2SetTime",
                                                 "fmi2SetContinuousStates",
                                                 "fmi2GetDerivatives",
                                                 "fmi2GetEventIndicators",
                                                 "fmi2GetContinuousStates",
                                                 "fmi2GetNominalsOfContinuousStates",
                                                 "fmi2SetRealInputDerivatives",
                                                 "fmi2GetRealOutputDerivatives",
                                                 "fmi2DoStep",
                                                 "fmi2CancelStep",
                                                 "fmi2GetStatus",
                                                 "fmi2GetRealStatus",
                                                 "fmi2GetIntegerStatus",
                                                 "fmi2GetBooleanStatus",
                                                 "fmi2GetStringStatus"};
  for (const fs::path& binary : std::vector<fs::path>{
           kCstrContents / "binaries/linux64/cstr.so",
           fs::path(GAINSCHED_TEST_FMU_MODELS_DIR) / "co_simulation_only_fmu_contents/binaries/"
                                                     "linux64/cstr.so"}) {
    void* library = ::dlopen(binary.c_str(), RTLD_NOW | RTLD_LOCAL);
    ASSERT_NE(library, nullptr) << ::dlerror();
    for (const char* name : functions)
      EXPECT_NE(::dlsym(library, name), nullptr) << binary << " does not export " << name;
    // Unsupported capabilities answer fmi2Error (3), with no instance even.
    using GetFmuState = int (*)(void*, void**);
    void* state = nullptr;
    EXPECT_EQ(reinterpret_cast<GetFmuState>(::dlsym(library, "fmi2GetFMUstate"))(nullptr, &state),
              3);
    ::dlclose(library);
  }
}

// Each thread drives its own FMI instance; the policy and learning curve are those of 1 thread.
TEST_F(FmuPlant, TrainingOnTwoThreadsIsBitwiseOneThread) {
  const fs::path file = training_with(2);
  std::string outputs[2];
  for (int threads : {1, 2}) {
    const fs::path out = folder_ / ("threads" + std::to_string(threads));
    const auto result = run_shell(std::string(GAINSCHED_CLI) + " train " + file.string() +
                                  " --controller static_pid --seed 3 --threads " +
                                  std::to_string(threads) + " --out " + out.string());
    ASSERT_EQ(result.status, 0) << result.output;
    outputs[threads - 1] = read_text(out / "policy.json") + read_text(out / "learning_curve.csv");
  }
  EXPECT_FALSE(outputs[0].empty());
  EXPECT_EQ(outputs[0], outputs[1]);
}

// A fixed parameter of an FMU can be drawn per rollout and set per sub-episode: parameters are
// constant over a sub-episode, and both interfaces set them before fmi2EnterInitializationMode
// (Model Exchange resets and re-initialises its instance when they change, Co-Simulation
// initialises afresh at every sub-episode). The strict test FMUs refuse a parameter set after
// it, so a value set too late would fail the rollout. Each rollout is the rollout of an
// experiment whose plant.parameters are its values.
TEST_F(FmuPlant, FixedParametersAreDrawnAndSetPerSubEpisodeBeforeInitialisation) {
  const std::string scenario = "steps: 8, setpoints: {Cb: 0.2, V: 100}";
  const auto experiment = [&](const std::string& plant_settings, const std::string& more) {
    const fs::path file = folder_ / "parameters.yaml";
    std::ofstream(file) << "include: " << (kSource / "examples/fmu_plant/static_pid.yaml").string()
                        << "\nplant:\n  settings:\n"
                        << plant_settings << more << "scenarios:\n  drawn: {" << scenario
                        << ", parameters: {UA: {uniform: {low: 45000, high: 55000}}}}\n"
                        << "  two: {" << scenario
                        << ", parameters: {UA: 45000}, sub_episodes: [{}, {parameters: {UA: "
                           "55000}}]}\n  one: {"
                        << scenario << "}\n";
    return Experiment::load(file);
  };
  const auto cost = [](const Experiment& e, const std::string& name, std::uint64_t seed) {
    ClosedLoop loop(e.plant(), e.loop(), e.integrator(), e.create_controller("static_pid"));
    return loop.run(e.scenario(name), seed, false);
  };
  const auto fixed_ua = [](double ua) {
    return fmt::format("  parameters: {{UA: {:.17g}}}\n", ua);
  };
  for (const std::string fmu : {"strict_fixed.fmu", "strict_fixed_co_simulation.fmu"}) {
    SCOPED_TRACE(fmu);
    std::string settings = "    fmu: " + (kTestFmus / fmu).string() + "\n";
    if (fmu == "strict_fixed_co_simulation.fmu")
      settings += "    states: [Ca, Cb, Cc, T, V]\n";
    const auto sampled = experiment(settings, "");
    // One ClosedLoop (one FMU instance) for every rollout: the draws change its parameters.
    ClosedLoop loop(sampled->plant(), sampled->loop(), sampled->integrator(),
                    sampled->create_controller("static_pid"));
    for (const std::uint64_t seed : {1u, 2u}) {
      const EpisodeResult drawn = loop.run(sampled->scenario("drawn"), seed, false);
      ASSERT_EQ(drawn.drawn_parameters.size(), 1u);
      const auto reference = experiment(settings, fixed_ua(drawn.drawn_parameters[0]));
      EXPECT_EQ(drawn.total_cost, cost(*reference, "one", 0).total_cost) << "seed " << seed;
    }
    // A new fixed value in sub-episode 1 reaches the FMU before it is initialised again.
    const EpisodeResult two = loop.run(sampled->scenario("two"), 0, false);
    ASSERT_EQ(two.sub_episode_costs.size(), 2u);
    EXPECT_EQ(two.sub_episode_costs[0],
              cost(*experiment(settings, fixed_ua(45000)), "one", 0).total_cost);
    EXPECT_EQ(two.sub_episode_costs[1],
              cost(*experiment(settings, fixed_ua(55000)), "one", 0).total_cost);
    EXPECT_NE(two.sub_episode_costs[0], two.sub_episode_costs[1]);
  }
}

}  // namespace
}  // namespace gs
