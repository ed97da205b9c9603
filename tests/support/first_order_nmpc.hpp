#pragma once
// The nmpc tests' linear plant: first_order (x' = (K u - x) / tau, K = 2, tau = 0.5, u in
// [-10, 10]) at dt = 0.1, integrated to 1e-12, x tracked at the cost (r - x)^2 + 0.01 du^2,
// where one Gauss-Newton step is exact; and one rollout of a controller with what it recorded.

#include <algorithm>
#include <string>

#include <nlohmann/json.hpp>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/trajectory.hpp"

namespace gs::testing {

/// `constraints`: loop.constraints in flow style (empty: none); `rest`: the scenarios and
/// controllers sections.
inline std::string first_order_nmpc_experiment(const std::string& constraints,
                                               const std::string& rest) {
  return R"(
plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}}
integrator: {method: dopri5, rtol: 1.0e-12, atol: 1.0e-12}
loop:
  dt: 0.1
  controlled: [x]
  cost: {setpoint_error: {x: 1.0}, input_change: {u: 0.01}}
)" + (constraints.empty() ? std::string() : "  constraints: " + constraints + "\n") +
         rest;
}

struct NmpcRollout {
  Trajectory record;
  nlohmann::json statistics;
  double cost = 0.0;
  /// The largest value of `column` over the rollout.
  double largest(const std::string& column) const {
    double value = -1e300;
    for (std::size_t k = 0; k < record.rows(); ++k)
      value = std::max(value, record.at(k, record.column(column)));
    return value;
  }
};

/// One noise-free rollout of `controller` on `scenario` (seed 0).
inline NmpcRollout roll_out_nmpc(const Experiment& experiment, const std::string& controller,
                                 const std::string& scenario) {
  ClosedLoop loop(experiment.plant(), experiment.loop(), experiment.integrator(),
                  experiment.create_controller(controller));
  NmpcRollout rollout{Trajectory(loop.trajectory_columns()), {}, 0.0};
  rollout.cost = loop.run(experiment.scenario(scenario), 0, false, &rollout.record).total_cost;
  rollout.statistics = loop.controller().statistics();
  return rollout;
}

}  // namespace gs::testing
