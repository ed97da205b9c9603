// Behavioural cloning (`training.start: cloned`): a cirl network fitted to a teacher's PID gains
// along the teacher's own training trajectories, then handed to the optimizer as its first
// candidate; and the refusals of a teacher that cannot teach.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/training/behaviour_cloning.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"
#include "reference_pid.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

const std::string kGainSchedule = GAINSCHED_SOURCE_DIR "/examples/cstr_paper/gain_schedule.yaml";

// The example's cirl_cloned, trained by one evaluation (its cloned start, PSO's first candidate),
// on one noisy episode of the training scenario, cloned from `teacher`.
std::unique_ptr<Experiment> cloning_experiment(const std::string& teacher) {
  const std::filesystem::path file =
      std::filesystem::path(::testing::TempDir()) / ("cloning_from_" + teacher + ".yaml");
  std::ofstream(file) << "include: " << kGainSchedule << R"(
controllers:
  cirl_cloned:
    training:
      teacher: )" << teacher
                      << R"(
      settings: {random_candidates: 1, particles: 1, iterations: 1}
      evaluations: 1
      episodes: 1
)";
  return Experiment::load(file);
}

TEST(BehaviourCloning, TheClonedNetworkTracksTheDesignedTableAlongItsTrajectories) {
  const auto experiment = cloning_experiment("designed_simc_pi");
  const TrainingSpec spec = experiment->training("cirl_cloned", "");
  ASSERT_TRUE(spec.cloning);
  EXPECT_EQ(training_fingerprint(spec)["start"], "cloned");
  EXPECT_EQ(training_fingerprint(spec)["cloning"]["teacher"], "designed_simc_pi");
  const TrainingOutcome outcome = train(*experiment, "cirl_cloned", spec, 1);
  ASSERT_TRUE(outcome.cloning);
  const CloningReport& report = *outcome.cloning;
  EXPECT_EQ(report.samples, 360u);  // one episode of the training scenario, 3 x 120 steps
  EXPECT_LT(report.final_loss, 1e-3 * report.initial_loss);
  ASSERT_EQ(report.gains.size(), 6u);
  // The table reads the current setpoint, the network the shown one (lagged by the paper's
  // setpoint_lag): right after each step of the setpoint the student cannot know the new gains
  // yet, which bounds the worst error (half of kp_Cb's range); the rms is within 10 %.
  for (const auto& gain : report.gains) {
    EXPECT_LT(gain.rms, 0.1) << gain.gain;
    EXPECT_LT(gain.max, 0.6) << gain.gain;
  }
  // The one evaluation was of the cloned weights: they are the best, and the error measured
  // again through the controller with them is the report's, bit for bit.
  const std::vector<GainFitError> again =
      compare_with_teacher(*experiment, "cirl_cloned", outcome.best, spec);
  ASSERT_EQ(again.size(), report.gains.size());
  for (std::size_t g = 0; g < again.size(); ++g) {
    EXPECT_EQ(again[g].gain, report.gains[g].gain);
    EXPECT_EQ(again[g].rms, report.gains[g].rms);
    EXPECT_EQ(again[g].max, report.gains[g].max);
  }
  // The report travels with the outcome (training records, the study's summary).
  const TrainingOutcome read = training_outcome_from_json(to_json(outcome));
  ASSERT_TRUE(read.cloning);
  EXPECT_EQ(to_json(*read.cloning), to_json(report));
}

TEST(BehaviourCloning, AConstantTeacherIsClonedToAThousandthOfTheBounds) {
  // A pid holds its gains: the network must learn to output constants, which tanh layers can,
  // so the error is the optimizer's alone (relative to the student's bound widths).
  const auto experiment = cloning_experiment("static_pid");
  const TrainingSpec spec = experiment->training("cirl_cloned", "");
  const ClonedPolicy cloned = clone_teacher(*experiment, "cirl_cloned", spec);
  for (const auto& gain : cloned.report.gains) {
    EXPECT_LT(gain.rms, 5e-3) << gain.gain;
    EXPECT_LT(gain.max, 1e-2) << gain.gain;
  }
  // kp_Cb: the cirl bounds [-5, 140] are the scale of a constant teacher.
  EXPECT_EQ(cloned.report.gains[0].gain, "kp_Cb");
  EXPECT_EQ(cloned.report.gains[0].scale, 145.0);
  // Same seed, same weights.
  EXPECT_EQ(clone_teacher(*experiment, "cirl_cloned", spec).parameters, cloned.parameters);
}

// What loading refuses of a `student` controller of `plugin` with `training` (after its
// optimizer and scenarios), next to a pid and an mlp.
std::string refusal(const std::string& training, const std::string& plugin = "cirl") {
  try {
    Experiment::parse(R"(preset: paper
controllers:
  static_pid:
    plugin: pid
    settings:
      )" + testing::kReferencePidLoops +
                          R"(
  pure_rl:
    plugin: mlp
  student:
    plugin: )" + plugin + R"(
    training:
      optimizer: random_search
      scenarios: [training]
)" + training,
                      "refusal.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(BehaviourCloning, AnUnknownTeacherIsRefusedWithTheNearestName) {
  EXPECT_THAT(refusal("      start: cloned\n      teacher: static_pdi\n"),
              HasSubstr("refusal.yaml:15:16: controllers.student.training.teacher: no controller "
                        "named 'static_pdi' to clone; did you mean 'static_pid'? (controllers: "
                        "static_pid, pure_rl, student)"));
}

TEST(BehaviourCloning, ATeacherThatOutputsNoGainsIsRefused) {
  EXPECT_THAT(refusal("      start: cloned\n      teacher: pure_rl\n"),
              HasSubstr("refusal.yaml:15:16: controllers.student.training.teacher: teacher "
                        "'pure_rl' (plugin 'mlp') is not a controller of PID gains for "
                        "'student': its signals lack kp_Cb, tau_i_Cb, tau_d_Cb, kp_V, tau_i_V, "
                        "tau_d_V"));
}

TEST(BehaviourCloning, AStudentCannotTeachItselfNorCloneWithoutStartCloned) {
  EXPECT_THAT(refusal("      start: cloned\n      teacher: student\n"),
              HasSubstr("controllers.student.training.teacher: 'student' cannot be its own "
                        "teacher"));
  EXPECT_THAT(refusal("      teacher: static_pid\n"),
              HasSubstr("refusal.yaml:14:16: controllers.student.training.teacher: is only read "
                        "with start: cloned (start is 'random')"));
  EXPECT_THAT(refusal("      start: cloned\n"),
              HasSubstr("controllers.student.training: start: cloned needs teacher:"));
  EXPECT_THAT(refusal("      start: cloned\n      teacher: static_pid\n"
                      "      cloning: {learning_rate: 0}\n"),
              HasSubstr("controllers.student.training.cloning.learning_rate: expected a positive "
                        "step size, found 0"));
}

TEST(BehaviourCloning, AStudentWithoutANetworkOfGainsIsRefused) {
  EXPECT_THAT(refusal("      start: cloned\n      teacher: static_pid\n", "mlp"),
              HasSubstr("refusal.yaml:15:16: controllers.student.training.teacher: start: cloned "
                        "needs a controller whose network outputs PID gains (plugin cirl); "
                        "'student' (plugin 'mlp') is not one"));
}

// Full-batch cloning holds every teacher step at once: episodes x the training scenarios' steps x
// the bytes of a step is checked when the file is loaded, before anything is recorded (case 10
// of reliability round 2: 20 episodes of 1e6 steps ended in a bare std::bad_alloc).
TEST(BehaviourCloning, TeacherDataBeyondTheLimitIsRefusedWhereEpisodesIsWritten) {
  const std::string refused =
      refusal("      episodes: 10000\n      start: cloned\n      teacher: static_pid\n");
  EXPECT_THAT(refused, HasSubstr("refusal.yaml:14:17: controllers.student.training.episodes: "
                                 "start: cloned records episodes x the steps of "
                                 "training.scenarios: 10000 episode(s) x 360 step(s) x "));
  EXPECT_THAT(refused, HasSubstr("GB of teacher data, more than the limit of 1073741824 bytes "
                                 "(limits::cloning_dataset_bytes)"));
  // A budget's episodes are the ones recorded when it is applied: checked too, located there.
  const std::string budget = refusal(
      "      start: cloned\n      teacher: static_pid\n"
      "      budgets: {big: {episodes: 10000}}\n");
  EXPECT_THAT(budget, HasSubstr("controllers.student.training.budgets.big.episodes: start: "
                                "cloned records episodes x the steps of training.scenarios: "
                                "10000 episode(s)"));
  EXPECT_EQ(refusal("      episodes: 10\n      start: cloned\n      teacher: static_pid\n"),
            "(accepted)");
}

TEST(BehaviourCloning, IterationsBeyondTheLimitAreRefused) {
  EXPECT_THAT(refusal("      start: cloned\n      teacher: static_pid\n"
                      "      cloning: {iterations: 1000000001}\n"),
              HasSubstr("controllers.student.training.cloning.iterations: 1000000001 iterations "
                        "is more than the limit of 1000000 (limits::cloning_iterations)"));
}

}  // namespace
}  // namespace gs
