// The cost of the `ekf` estimator per control interval on the paper's CSTR (issue 26): one
// predict() (the interval integrated with its sensitivities, the covariance propagated) and one
// update() (the correction with Cb, T and V), with Caf estimated as a random walk, over a
// recorded closed loop: the reference's CIRL policy on test_disturbance (Caf steps to 1.75 at step
// 71), noise on. Each benchmark iteration is the whole 119-interval episode; the counter is the
// thread CPU time per interval, in microseconds, to set beside one NMPC step (gainsched_nmpc_step).
// Run it alone, on one core:
//   taskset -c 0 build/bin/gainsched_ekf_update
#include <benchmark/benchmark.h>

#include <ctime>
#include <vector>

#include "bench_support.hpp"
#include "gainsched/estimator.hpp"

namespace gs::bench {
namespace {

void BM_EkfIntervalPaperCstr(benchmark::State& state) {
  const auto experiment =
      Experiment::load(source_path("examples/cstr_paper/disturbance_rejection.yaml"));
  const Plant& plant = experiment->plant();
  const Scenario& scenario = experiment->scenario("test_disturbance");
  auto cirl = experiment->create_controller("cirl");
  std::ifstream policy(source_path("examples/cstr_paper/policies/cirl_dist0.json"));
  cirl->load(nlohmann::json::parse(policy));
  ClosedLoop loop(plant, experiment->loop(), experiment->integrator(), std::move(cirl));
  Trajectory recorded(loop.trajectory_columns(scenario));
  loop.run(scenario, 1, true, &recorded);
  MeasurementModel measured;
  for (const char* name : {"Cb", "T", "V"}) {
    measured.states.push_back(plant.state_index(name));
    measured.noise_std.push_back(0.0);
  }
  const ConfigNode settings = ConfigNode::parse(
      "augment: [Caf]\nobservability: off\nmeasurement_noise: {Cb: 0.000577, T: 0.0577, V: "
      "0.00577}\n",
      "ekf.yaml");
  auto ekf = experiment->loader().create_estimator(
      "ekf", EstimatorArgs{settings, plant, experiment->control_loop(), measured,
                           &experiment->loop(), &experiment->integrator()});
  std::vector<std::size_t> u_columns, y_columns;
  for (const auto& u : plant.inputs())
    u_columns.push_back(recorded.column(u.name));
  for (std::size_t i : measured.states)
    y_columns.push_back(recorded.column(plant.states()[i].name));
  const std::size_t time = recorded.time_column();
  std::vector<double> u(u_columns.size()), y(y_columns.size());
  double cpu = 0.0;
  std::size_t intervals = 0;
  for (auto _ : state) {
    ekf->reset(experiment->loop().initial_state, 1);
    const double started = thread_cpu_seconds();
    for (std::size_t r = 0; r < recorded.rows(); ++r) {
      for (std::size_t i = 0; i < u.size(); ++i)
        u[i] = recorded.at(r, u_columns[i]);
      for (std::size_t j = 0; j < y.size(); ++j)
        y[j] = recorded.at(r, y_columns[j]);
      ekf->predict(recorded.at(r, time), u);
      ekf->update(y);
    }
    cpu += thread_cpu_seconds() - started;
    intervals += recorded.rows();
    benchmark::DoNotOptimize(ekf->estimate().data());
  }
  state.counters["cpu_per_interval_us"] = 1e6 * cpu / static_cast<double>(intervals);
  state.counters["Caf_hat_last"] = ekf->estimate()[plant.state_count()];
}
BENCHMARK(BM_EkfIntervalPaperCstr)->Unit(benchmark::kMillisecond)->Iterations(20);

}  // namespace
}  // namespace gs::bench

BENCHMARK_MAIN();
