#pragma once
// What the benchmarks share: the reference's open-loop input sequence (the one schedule every
// integrator is timed and checked on) and the CIRL setup of the paper's setpoint-tracking example.

#include <cmath>
#include <cstddef>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/closed_loop.hpp"
#include "gainsched/experiment.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/plugin_loader.hpp"

namespace gs::bench {

/// One row of tests/reference/cirl-cstr/cstr_open_loop.csv: the inputs held over step k and
/// the reference's state after it.
struct OpenLoopRow {
  double tc = 0.0;
  double fin = 0.0;
  std::vector<double> state;
};

inline std::string source_path(const std::string& relative) {
  return std::string(GAINSCHED_SOURCE_DIR) + "/" + relative;
}

inline std::vector<OpenLoopRow> read_open_loop() {
  const std::string file = source_path("tests/reference/cirl-cstr/cstr_open_loop.csv");
  std::ifstream in(file);
  if (!in)
    throw std::runtime_error("cannot open " + file);
  std::string line;
  std::getline(in, line);  // header k,Tc,Fin,Ca,Cb,Cc,T,V
  std::vector<OpenLoopRow> rows;
  while (std::getline(in, line)) {
    // The reference files have Windows line endings.
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    if (line.empty())
      continue;
    std::vector<double> values;
    std::stringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ','))
      values.push_back(std::stod(field));
    if (values.size() != 8)
      throw std::runtime_error("bad row in " + file + ": " + line);
    rows.push_back({values[1], values[2], {values.begin() + 3, values.end()}});
  }
  return rows;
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
