// The fmu plant: the shipped CSTR FMU (examples/fmu_plant/cstr) against the native cstr plant,
// the refusals of broken FMUs (tests/fmu/models), FMU errors as integration failures, training
// on 1 and 2 threads, and the private unpack folder.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "gainsched/closed_loop.hpp"
#include "gainsched/error.hpp"
#include "gainsched/experiment.hpp"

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
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              ("gainsched-fmu-test-" + std::to_string(::getpid()) + "-" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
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

}  // namespace
}  // namespace gs
