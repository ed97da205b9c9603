#pragma once
// What the benchmarks share: the reference's open-loop input sequence (the one schedule every
// integrator is timed and checked on) and the CIRL setup of the paper's setpoint-tracking example.

#include <cmath>
#include <cstddef>
#include <ctime>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/plugin_loader.hpp"
#include "reference_table.hpp"

namespace gs::bench {

using testing::OpenLoopRow;

inline std::string source_path(const std::string& relative) {
  return std::string(GAINSCHED_SOURCE_DIR) + "/" + relative;
}

/// The calling thread's CPU time, s: what a benchmark counts, whatever else the machine runs.
inline double thread_cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

/// The reference's open-loop schedule (tests/support/reference_table.hpp, the tests' reader).
inline std::vector<OpenLoopRow> read_open_loop() {
  return testing::reference_open_loop();
}

/// The reference's control interval: 120 points over [0, 100].
constexpr double kDt = 100.0 / 119.0;

/// The integrator settings timed everywhere: every method at the reference's tolerance
/// (LSODA's default 1.49e-8, rounded as in the issue) and at 1e-10.
inline IntegratorSettings settings_for(IntegrationMethod method, double tol) {
  IntegratorSettings settings;
  settings.method = method;
  settings.rtol = tol;
  settings.atol = tol;
  return settings;
}

/// The paper's setpoint-tracking experiment with the reference's CIRL policy loaded: a trained
/// policy, so the closed loop runs where training spends most of its time, near the setpoints.
struct CirlSetup {
  std::unique_ptr<Experiment> experiment;
  PluginPtr<Controller> controller;

  CirlSetup()
      : experiment(Experiment::load(source_path("examples/cstr_paper/setpoint_tracking.yaml"))),
        controller(experiment->create_controller("cirl")) {
    std::ifstream in(source_path("examples/cstr_paper/policies/cirl_dist0.json"));
    controller->load(nlohmann::json::parse(in));
  }

  /// A closed loop of the CIRL policy with `integrator` instead of the experiment's.
  std::unique_ptr<ClosedLoop> closed_loop(const IntegratorSettings& integrator) const {
    return std::make_unique<ClosedLoop>(experiment->plant(), experiment->loop(), integrator,
                                        clone_controller(controller));
  }
};

}  // namespace gs::bench
