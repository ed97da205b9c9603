// Results that cannot be mixed, overwritten or lost, at the library's level: every writer's path
// stays inside its output folder (the second line of defence behind the loader's name checks),
// interrupted writes leave nothing a later run keeps, the thread pool fails cleanly, and a
// fingerprint names what changed between a checkpoint's experiment and this one.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "base_experiment.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/study/policy_file.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/engine/training/fingerprint.hpp"
#include "gainsched/engine/training/thread_pool.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"
#include "test_folder.hpp"

namespace {

namespace fs = std::filesystem;
using namespace gs;
using ::testing::HasSubstr;

// The reliability cases' base experiment: a first-order plant under one PID loop.
std::string base_experiment(const std::string& gain = "1.0", const std::string& steps = "50") {
  using gs::testing::base_with;
  using gs::testing::replaced;
  std::string text = base_with("K: 1.0", "K: " + gain);
  text = replaced(text, "  noise:\n    distribution: gaussian\n    scale: {x: 0.01}\n", "");
  text = replaced(text, "    steps: 50\n", "    steps: " + steps + "\n");
  text = replaced(text, "{batch_size: 10}", "{batch_size: 5}");
  text = replaced(text, "      evaluations: 100\n",
                  "      evaluations: 10\n      checkpoint_every: 1\n");
  text = replaced(text, "run:\n  test_scenarios: [s1, s2]\n  seeds: 2\n  reps: 3\n",
                  "run: {test_scenarios: [s1, s2], seeds: 1, reps: 1}\n");
  return text;
}

class OutputIntegrity : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = gs::testing::cleared_test_folder("integrity");
    fs::create_directories(root_ / "out");
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

TEST_F(OutputIntegrity, PathInsideKeepsPlainNamesAndRefusesEveryWayOut) {
  const fs::path out = root_ / "out";
  EXPECT_EQ(path_inside(out, "policy.json"), out / "policy.json");
  EXPECT_EQ(path_inside(out, "policies/p1/seed0/policy.json"),
            out / "policies/p1/seed0/policy.json");
  EXPECT_EQ(path_inside(out, "a/../b.csv"), out / "a/../b.csv");  // still inside
  EXPECT_EQ(path_inside(fs::path(out.string() + "/"), "x.csv"),
            fs::path(out.string() + "/") / "x.csv");
  for (const std::string hostile :
       {"../escape.csv", "../../../../tmp/x/PWNED_ctrl__s1.csv", "a/../../escape", "..", ".", "",
        "/tmp/absolute.csv", "p1/../../out-sibling/x.csv"}) {
    try {
      path_inside(out, hostile);
      ADD_FAILURE() << "accepted '" << hostile << "'";
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), HasSubstr("refusing to write '" + hostile + "' in the output folder '" +
                                      out.string() + "'"));
    }
  }
  try {
    path_inside(out, "../out-sibling/x.csv");
    FAIL();
  } catch (const ConfigError& e) {
    // "out-sibling" starts like "out" but is not inside it.
    EXPECT_THAT(e.what(), HasSubstr("it resolves to '" + (root_ / "out-sibling/x.csv").string() +
                                    "', outside the folder"));
  }
  // A symbolic link inside the folder that leads out of it is followed, and refused.
  fs::create_directory_symlink(root_, out / "link");
  EXPECT_THROW(path_inside(out, "link/x.csv"), ConfigError);
}

TEST_F(OutputIntegrity, AStudyWriterRefusesAHostileNameThatGotPastTheLoader) {
  // The names here never went through the loader: the writer alone must refuse them.
  const auto experiment = Experiment::parse(base_experiment(), "base.yaml");
  StudyResult result;
  result.plan.controllers = {"p1"};
  result.plan.test_scenarios = {"s1"};
  StudyPolicy policy;
  policy.controller = "p1";
  policy.parameters = experiment->create_controller("p1")->parameters();
  result.policies.push_back(policy);
  StudyEvaluation evaluation;
  evaluation.controller = "p1";
  evaluation.scenario = "/../../../../ESCAPED";  // p1__/../../../../ESCAPED.csv
  evaluation.first_rollout = Trajectory({"x"});
  result.evaluations.push_back(evaluation);
  const fs::path out = root_ / "out" / "study";
  try {
    write_study(*experiment, result, out, [](const std::string&) {});
    FAIL() << "a hostile scenario name was written";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("refusing to write 'p1__/../../../../ESCAPED.csv'"));
    EXPECT_THAT(e.what(), HasSubstr("outside the folder"));
  }
  for (const auto& entry : fs::recursive_directory_iterator(root_))
    EXPECT_EQ(entry.path().filename().string().find("ESCAPED"), std::string::npos) << entry.path();
}

TEST_F(OutputIntegrity, StaleTemporariesOfOurPatternAloneAreRemoved) {
  const fs::path out = root_ / "out";
  fs::create_directories(out / "policies" / "p1");
  for (const char* name :
       {".policy.json.tmp.12969", "policies/p1/.policy.json.tmp.7", ".checkpoint.json.tmp.1",
        "keep.tmp.12", ".keep.tmp.", ".keep.tmp.1x", "policy.json"}) {
    std::ofstream(out / name) << "x";
  }
  EXPECT_EQ(remove_stale_temporaries(out), 3u);
  EXPECT_FALSE(fs::exists(out / ".policy.json.tmp.12969"));
  EXPECT_FALSE(fs::exists(out / "policies/p1/.policy.json.tmp.7"));
  EXPECT_FALSE(fs::exists(out / ".checkpoint.json.tmp.1"));
  for (const char* kept : {"keep.tmp.12", ".keep.tmp.", ".keep.tmp.1x", "policy.json"})
    EXPECT_TRUE(fs::exists(out / kept)) << kept;
  EXPECT_EQ(temporary_sibling(out / "a.png"), out / (".a.png.tmp." + std::to_string(::getpid())));
}

TEST(ThreadPoolLimits, MoreThanTheCapIsRefusedWithTheCap) {
  try {
    ThreadPool pool(ThreadPool::kMaxThreads + 1);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("257 worker threads asked for: at most 256"));
  }
  ThreadPool pool(ThreadPool::kMaxThreads);
  EXPECT_EQ(pool.size(), 256u);
}

TEST(Fingerprint, NumbersAreCanonicalAndKeysSorted) {
  const auto written = [](const std::string& text) {
    return canonical_json(ConfigNode::parse(text, "t.yaml"));
  };
  EXPECT_EQ(written("{b: 1.0, a: [1e0, 2], c: x}"), written("{a: [1, 2.0], c: x, b: 1}"));
  EXPECT_EQ(written("{a: 0.1}").dump(), R"({"a":0.1})");
  EXPECT_EQ(written("{a: 01x}").dump(), R"({"a":"01x"})");
  EXPECT_NE(written("{a: 0.1}"), written("{a: 0.10000000000000002}"));
}

TEST(Fingerprint, DifferencesNameThePartThatChanged) {
  const auto base = Experiment::parse(base_experiment(), "base.yaml");
  const nlohmann::json before = experiment_fingerprint(*base, "p1");
  EXPECT_TRUE(fingerprint_differences(before, before).empty());

  const auto changed = Experiment::parse(base_experiment("3.0", "60"), "base.yaml");
  EXPECT_THAT(
      fingerprint_differences(experiment_fingerprint(*changed, "p1"), before),
      ::testing::ElementsAre("plant.parameters.K 3.0 (was 1.0)", "scenarios.s1.steps 60 (was 50)"));

  nlohmann::json other_plugin = before;
  other_plugin["plugins"]["optimizer random_search"] = "0.9";
  other_plugin["gainsched"] = "0.0.1";
  const auto differences = fingerprint_differences(before, other_plugin);
  ASSERT_EQ(differences.size(), 2u);
  EXPECT_THAT(differences[0], ::testing::MatchesRegex("gainsched \".*\" \\(was \"0.0.1\"\\)"));
  EXPECT_THAT(differences[1],
              ::testing::MatchesRegex("plugin optimizer random_search .* \\(was 0.9\\)"));

  // A training's fingerprint leaves out what does not change the training.
  const auto other_run = Experiment::parse(
      base_experiment() + "simulate: {controller: p1, scenario: s2}\n", "base.yaml");
  EXPECT_TRUE(fingerprint_differences(experiment_fingerprint(*other_run, "p1"), before).empty());
  EXPECT_FALSE(
      fingerprint_differences(experiment_fingerprint(*other_run), experiment_fingerprint(*base))
          .empty());
}

TEST_F(OutputIntegrity, ACheckpointOfAChangedExperimentIsNotResumed) {
  const auto experiment = Experiment::parse(base_experiment(), "base.yaml");
  const TrainingSpec spec = experiment->training("p1", "");
  TrainingRunOptions options;
  options.threads = 1;
  options.checkpoint_file = root_ / "out" / "checkpoint.json";
  train(*experiment, "p1", spec, options);
  TrainingRunOptions resume;
  resume.threads = 1;
  resume.resume_from = read_checkpoint(options.checkpoint_file);
  EXPECT_NO_THROW(train(*experiment, "p1", spec, resume));

  const auto changed = Experiment::parse(base_experiment("3.0"), "base.yaml");
  try {
    train(*changed, "p1", changed->training("p1", ""), resume);
    FAIL() << "resumed a checkpoint of another plant";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("the checkpoint was made for another experiment: "
                          "plant.parameters.K 3.0 (was 1.0); resume with the experiment as "
                          "it was"));
  }
}

TEST_F(OutputIntegrity, APolicyIsLoadedOnlyWithinItsBoundsAndForItsController) {
  const auto experiment = Experiment::parse(base_experiment(), "base.yaml");
  auto trained = experiment->create_controller("p1");
  nlohmann::json policy = trained->save();
  policy["gainsched"] = policy_record(*experiment, "p1", *trained);
  const fs::path file = root_ / "policy.json";
  PolicyLoadOptions options;
  std::vector<std::string> notes;
  options.warn = [&](const std::string& text) { notes.push_back(text); };
  auto controller = experiment->create_controller("p1");
  EXPECT_NO_THROW(load_policy(*experiment, "p1", controller, policy, file, options));
  EXPECT_TRUE(notes.empty());

  for (const auto& [name, value, bounds] :
       {std::tuple<std::string, double, std::string>{"x.kp", 1e6, "[0, 3]"},
        {"x.tau_i", 0.0, "[0.05, 3]"},
        {"x.tau_i", -1.0, "[0.05, 3]"}}) {
    nlohmann::json bad = policy;
    bad["parameters"][name] = value;
    try {
      load_policy(*experiment, "p1", controller, bad, file, options);
      ADD_FAILURE() << name << " = " << value << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(),
                  HasSubstr("policy file '" + file.string() + "': parameter " + name + " is " +
                            fmt::format("{}", value) + ", outside its bounds " + bounds));
    }
  }

  // Trained for controller p1 of 'base': refused for p2 of 'other', unless allowed.
  std::string other_text = base_experiment();
  other_text.replace(other_text.find("name: base"), 10, "name: other");
  other_text.replace(other_text.find("  p1:"), 5, "  p2:");
  const auto other = Experiment::parse(other_text, "other.yaml");
  auto p2 = other->create_controller("p2");
  try {
    load_policy(*other, "p2", p2, policy, file, options);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("was trained for another controller or experiment: this is "
                                    "controller \"p2\" (trained for \"p1\"); experiment \"other\" "
                                    "(trained for \"base\"); pass --allow-foreign-policy"));
  }
  options.allow_foreign = true;
  EXPECT_NO_THROW(load_policy(*other, "p2", p2, policy, file, options));
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_THAT(notes[0], HasSubstr("used anyway, as --allow-foreign-policy says"));

  // Without a record (the paper's shipped policies): accepted, with a note.
  policy.erase("gainsched");
  options.allow_foreign = false;
  EXPECT_NO_THROW(load_policy(*other, "p2", p2, policy, file, options));
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_THAT(notes[1], HasSubstr("has no record of what it was trained for"));
}

TEST_F(OutputIntegrity, PolicyFilesThatAreNotJsonOrNotFilesAreBadInput) {
  const fs::path big = root_ / "big.json";
  std::ofstream(big) << R"({"parameters": {"x.kp": 1e999}})";
  try {
    read_policy_file(big);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("policy file '" + big.string() + "' is not valid JSON"));
    EXPECT_THAT(e.what(), HasSubstr("number overflow parsing '1e999'"));
  }
  try {
    read_policy_file(root_);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("policy file '" + root_.string() + "' is a folder"));
  }
}

}  // namespace
