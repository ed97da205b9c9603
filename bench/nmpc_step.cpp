// One NMPC step on the paper's CSTR (issues 16 and 29): the nmpc controller (horizon 20) run
// through the paper's 119-step test scenario, noise off, warm-started from step to step as in a
// real run, every variant in the same run: converged (Ipopt) with the default `hessian: auto`
// (Gauss-Newton first), with the exact Hessian and with Gauss-Newton alone, and the real-time
// iteration (with and without its extra iterations). Each benchmark iteration is one
// episode. The counters, per step: the solve times the controller itself measured (median, 95th
// percentile, worst, ms), the iterations, the CPU time (the episode's thread CPU time over its
// steps, ms), and that CPU time as a number of closed-loop plant steps (BM_PlantStepPaperCstr,
// the CIRL closed-loop step of the micro-benchmarks, measured first in the same run); and the
// episode's cost. The real-time variant adds its feedback, preparation and integration medians.
// The offset-free NMPC (issue 26: the ekf's estimate with Caf, then the NMPC) on the disturbance
// study's test, both modes.
// Run it alone, on one core:
//   taskset -c 0 build/bin/gainsched_nmpc_step
#include <benchmark/benchmark.h>

#include <ctime>
#include <string>

#include "bench_support.hpp"
#include "estimated_controller.hpp"
#include "gainsched/engine/loop/controller_statistics.hpp"
#include "gainsched/estimator.hpp"

namespace gs::bench {
namespace {

std::unique_ptr<Experiment> paper_experiment(const std::string& plugin,
                                             const std::string& settings) {
  return Experiment::parse("name: nmpc_step\npreset: paper\ncontrollers:\n  c: {plugin: " + plugin +
                               ", settings: " + settings + "}\n",
                           "nmpc_step.yaml");
}

// The CPU time of one closed-loop step of the plant, ms: set by BM_PlantStepPaperCstr.
double g_plant_step_cpu_ms = 0.0;

// The closed-loop plant step of docs/performance.md (`CIRL closed-loop step`): the paper's
// training scenario with noise under the reference's CIRL policy, the experiment's integrator.
void BM_PlantStepPaperCstr(benchmark::State& state) {
  const CirlSetup setup;
  const auto loop = setup.closed_loop(setup.experiment->integrator());
  const Scenario& scenario = setup.experiment->scenario("training");
  std::size_t steps = 0;
  const double cpu = thread_cpu_seconds();
  for (auto _ : state) {
    benchmark::DoNotOptimize(loop->total_cost(scenario, 0, true));
    steps += scenario.total_steps();
  }
  g_plant_step_cpu_ms = 1e3 * (thread_cpu_seconds() - cpu) / static_cast<double>(steps);
  state.counters["cpu_per_step_us"] = 1e3 * g_plant_step_cpu_ms;
}
BENCHMARK(BM_PlantStepPaperCstr)->Unit(benchmark::kMillisecond)->Iterations(100);

// Episodes of `scenario` under the controllers `make()` returns, noise off, and the counters.
template <class MakeController>
void run_episodes(benchmark::State& state, const Experiment& experiment,
                  const std::string& scenario_name, MakeController make) {
  const Scenario& scenario = experiment.scenario(scenario_name);
  nlohmann::json statistics;
  double cost = 0.0;
  double cpu = 0.0;
  std::size_t steps = 0;
  for (auto _ : state) {
    // A fresh clone each episode: its statistics cover this episode alone.
    ClosedLoop loop(experiment.plant(), experiment.loop(), experiment.integrator(), make());
    const double started = thread_cpu_seconds();
    cost = loop.total_cost(scenario, 0, false);
    cpu += thread_cpu_seconds() - started;
    benchmark::DoNotOptimize(cost);
    statistics = summarize_statistics(loop.controller().statistics());
    steps += statistics["solves"].get<std::size_t>();
  }
  const auto median = [&](const char* key) { return statistics[key]["median"].get<double>(); };
  const auto& times = statistics["solve_time_ms"];
  state.counters["median_ms"] = times["median"].get<double>();
  state.counters["p95_ms"] = times["p95"].get<double>();
  state.counters["max_ms"] = times["max"].get<double>();
  state.counters["iterations_per_step"] =
      statistics["iterations"].get<double>() / statistics["solves"].get<double>();
  const double cpu_per_step_ms = 1e3 * cpu / static_cast<double>(steps);
  state.counters["cpu_per_step_ms"] = cpu_per_step_ms;
  if (g_plant_step_cpu_ms > 0.0)
    state.counters["plant_steps"] = cpu_per_step_ms / g_plant_step_cpu_ms;
  state.counters["failures"] = statistics["failures"].get<double>();
  state.counters["cost"] = cost;
  if (statistics.contains("feedback_time_ms")) {
    state.counters["feedback_median_ms"] = median("feedback_time_ms");
    state.counters["preparation_median_ms"] = median("preparation_time_ms");
    state.counters["integration_median_ms"] = median("integration_time_ms");
    state.counters["qp_preparation_median_ms"] = median("qp_preparation_time_ms");
    state.counters["qp_iterations_per_step"] =
        statistics["qp_iterations"].get<double>() / statistics["solves"].get<double>();
  }
}

void run_nmpc(benchmark::State& state, const std::string& settings) {
  const auto experiment = paper_experiment("nmpc", settings);
  run_episodes(state, *experiment, "test", [&] { return experiment->create_controller("c"); });
}

// The offset-free NMPC of docs/mpc.md#offset-free-nmpc on the disturbance study's test (Caf
// steps to 1.75 at step 71), noise off: the ekf, measuring Cb, T and V and augmented with Caf,
// then the NMPC with its estimate, one step of both timed together (cpu_per_step_ms; the
// solve times are the NMPC's alone). `cost` is the noise-free test cost; `noisy_mean_cost` the
// mean over seeds 0 to 9 with the paper's noise (ClosedLoop::total_cost), beside the plain
// NMPC's the same way (`plain_noisy_mean_cost`).
void run_offset_free(benchmark::State& state, const std::string& settings) {
  // The paper preset holds the disturbance study's test scenario.
  const auto study = paper_experiment("nmpc", settings);
  const Plant& plant = study->plant();
  MeasurementModel measured;
  for (const char* name : {"Cb", "T", "V"}) {
    measured.states.push_back(plant.state_index(name));
    measured.noise_std.push_back(0.0);
  }
  // Cc is not observable from Cb, T and V, and nothing the NMPC plans depends on it (the
  // product of the side reaction feeds back into no other state): the check is off.
  const ConfigNode ekf_settings =
      ConfigNode::parse("augment: [Caf]\nobservability: off\n", "ekf.yaml");
  const auto ekf = study->loader().create_estimator(
      "ekf", EstimatorArgs{ekf_settings, plant, study->control_loop(), measured, &study->loop(),
                           &study->integrator()});
  const auto nmpc = study->create_controller("c");
  const std::vector<double> x0 = study->loop().initial_state.empty() ? plant.default_initial_state()
                                                                     : study->loop().initial_state;
  const auto make = [&] {
    return PluginPtr<Controller>(
        nullptr,
        std::make_unique<EstimatedController>(nmpc->clone(), ekf->clone(), measured.states, x0),
        "nmpc_ekf");
  };
  run_episodes(state, *study, "test_disturbance", make);
  const auto noisy_mean = [&](PluginPtr<Controller> controller) {
    ClosedLoop loop(study->plant(), study->loop(), study->integrator(), std::move(controller));
    double sum = 0.0;
    for (std::uint64_t seed = 0; seed < 10; ++seed)
      sum += loop.total_cost(study->scenario("test_disturbance"), seed, true);
    return sum / 10.0;
  };
  state.counters["noisy_mean_cost"] = noisy_mean(make());
  state.counters["plain_noisy_mean_cost"] = noisy_mean(clone_controller(nmpc));
}

// The default: converged, `hessian: auto`, Gauss-Newton with the exact Hessian where it does
// not converge (docs/mpc.md#the-hessian).
void BM_NmpcStepPaperCstrN20(benchmark::State& state) {
  run_nmpc(state, "{horizon: 20}");
}
BENCHMARK(BM_NmpcStepPaperCstrN20)->Unit(benchmark::kMillisecond)->Iterations(3);

// Converged, the exact Lagrangian Hessian (second-order sensitivities) at every iteration.
void BM_NmpcStepPaperCstrN20Exact(benchmark::State& state) {
  run_nmpc(state, "{horizon: 20, hessian: exact}");
}
BENCHMARK(BM_NmpcStepPaperCstrN20Exact)->Unit(benchmark::kMillisecond)->Iterations(3);

// Converged, the objective's Hessian alone: no second-order work, where it converges.
void BM_NmpcStepPaperCstrN20GaussNewton(benchmark::State& state) {
  run_nmpc(state, "{horizon: 20, hessian: gauss_newton}");
}
BENCHMARK(BM_NmpcStepPaperCstrN20GaussNewton)->Unit(benchmark::kMillisecond)->Iterations(3);

// The real-time iteration (docs/mpc.md#converged-or-real-time): one Gauss-Newton step per
// interval, more where the first moved an input far.
void BM_NmpcStepPaperCstrN20RealTime(benchmark::State& state) {
  run_nmpc(state, "{horizon: 20, mode: real_time}");
}
BENCHMARK(BM_NmpcStepPaperCstrN20RealTime)->Unit(benchmark::kMillisecond)->Iterations(10);

// The pure real-time iteration: one Gauss-Newton step per interval whatever happens.
void BM_NmpcStepPaperCstrN20RealTimePure(benchmark::State& state) {
  run_nmpc(state, "{horizon: 20, mode: real_time, extra_iterations: 0}");
}
BENCHMARK(BM_NmpcStepPaperCstrN20RealTimePure)->Unit(benchmark::kMillisecond)->Iterations(10);

// Offset-free (issue 26): the ekf's estimate of the state and of Caf, then the NMPC, real time,
// iterating again within a step whose first move exceeds 1e-4 of an input's range: the estimate
// of Caf moves the optimum by less than the default 1 % per interval for many intervals after
// the step, and one Gauss-Newton step per interval then lags it (docs/mpc.md#offset-free-nmpc).
void BM_OffsetFreeNmpcStepPaperCstrN20RealTime(benchmark::State& state) {
  run_offset_free(state,
                  "{horizon: 20, mode: real_time, step_threshold: 0.0001, extra_iterations: 20}");
}
BENCHMARK(BM_OffsetFreeNmpcStepPaperCstrN20RealTime)->Unit(benchmark::kMillisecond)->Iterations(10);

// The same with the real-time mode's default thresholds.
void BM_OffsetFreeNmpcStepPaperCstrN20RealTimeDefault(benchmark::State& state) {
  run_offset_free(state, "{horizon: 20, mode: real_time}");
}
BENCHMARK(BM_OffsetFreeNmpcStepPaperCstrN20RealTimeDefault)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10);

// The same, converged (Ipopt, `hessian: auto`).
void BM_OffsetFreeNmpcStepPaperCstrN20(benchmark::State& state) {
  run_offset_free(state, "{horizon: 20}");
}
BENCHMARK(BM_OffsetFreeNmpcStepPaperCstrN20)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace gs::bench

BENCHMARK_MAIN();
