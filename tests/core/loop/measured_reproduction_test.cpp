// Every state measured by an ideal sensor reproduces the loop without sensors bit for bit, for
// the paper's controllers (pid, cirl, mlp, gain_table, nmpc), noise (which enters the state)
// and all; the `<state>_meas` columns are what the controller was given.

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;

// A file over an example of examples/cstr_paper with a short scenario and `extra` in `loop:`.
fs::path layered(const std::string& example, const std::string& extra, const std::string& tag) {
  const fs::path folder =
      fs::temp_directory_path() / ("gainsched-measured-" + std::to_string(::getpid()));
  fs::create_directories(folder);
  const fs::path file = folder / (tag + ".yaml");
  std::ofstream(file)
      << "include: " << GAINSCHED_SOURCE_DIR << "/examples/cstr_paper/" << example
      << "\nname: " << tag << "\nplugin_paths: [\"" << GAINSCHED_PLUGIN_DIR << "\"]\nloop: {"
      << extra
      << "}\nscenarios:\n  short:\n    steps: 12\n    setpoints: {Cb: {steps: [0, 6],"
         " values: [0.3, 0.6]}, V: 100}\n";
  return file;
}

Trajectory simulate(const Experiment& e, const std::string& controller) {
  ClosedLoop loop(e.plant(), e.loop(), e.integrator(), e.create_controller(controller));
  const Scenario& scenario = e.scenario("short");
  Trajectory record(loop.trajectory_columns(scenario));
  loop.run(scenario, 5, true, &record);
  return record;
}

struct Case {
  const char* example;
  const char* controller;
};

class MeasuredReproduction : public ::testing::TestWithParam<Case> {};

TEST_P(MeasuredReproduction, IdealSensorsOnEveryStateChangeNothing) {
  const Case c = GetParam();
  const std::string tag = std::string(c.controller);
  const auto plain = Experiment::load(layered(c.example, "", tag + "-plain"));
  const auto sensed = Experiment::load(
      layered(c.example, "measurements: {Ca: {}, Cb: {}, Cc: {}, T: {}, V: {}}", tag + "-sensed"));
  const Trajectory a = simulate(*plain, c.controller);
  const Trajectory b = simulate(*sensed, c.controller);
  ASSERT_EQ(b.columns().size(), a.columns().size() + 5);
  ASSERT_EQ(b.rows(), a.rows());
  for (std::size_t col = 0; col < a.columns().size(); ++col) {
    ASSERT_EQ(b.columns()[col], a.columns()[col]);
    for (std::size_t row = 0; row < a.rows(); ++row)
      ASSERT_EQ(b.at(row, col), a.at(row, col)) << a.columns()[col] << " row " << row;
  }
  // The paper's noise enters the state: step k's measurement is the state row k - 1 ends with.
  for (const std::string name : {"Ca", "Cb", "T", "V"}) {
    for (std::size_t row = 1; row < b.rows(); ++row)
      ASSERT_EQ(b.at(row, b.column(name + "_meas")), b.at(row - 1, b.column(name))) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(PaperControllers, MeasuredReproduction,
                         ::testing::Values(Case{"static_pid.yaml", "static_pid"},
                                           Case{"cirl_disturbance.yaml", "cirl_dist"},
                                           Case{"setpoint_tracking.yaml", "pure_rl"},
                                           Case{"gain_schedule.yaml", "designed_simc_pi"},
                                           Case{"setpoint_tracking.yaml", "nmpc"}),
                         [](const auto& test) { return std::string(test.param.controller); });

}  // namespace
}  // namespace gs
