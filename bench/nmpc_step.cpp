// One NMPC step on the paper's CSTR (issue 16): the nmpc controller (horizon 20) run through the
// paper's 119-step test scenario, noise off, warm-started from step to step as in a real run.
// Each benchmark iteration is one episode; the counters are the per-step solve times the
// controller itself measured (median, 95th percentile, worst), in milliseconds. Run it alone on
// a quiet machine, on one core:
//   taskset -c 0 build/bin/gainsched_nmpc_step
#include <benchmark/benchmark.h>

#include <string>

#include "bench_support.hpp"
#include "gainsched/engine/loop/controller_statistics.hpp"

namespace gs::bench {
namespace {

void run_nmpc(benchmark::State& state, const std::string& settings) {
  const auto experiment = Experiment::parse(
      "name: nmpc_step\npreset: paper\ncontrollers:\n  nmpc: {plugin: nmpc, settings: " + settings +
          "}\n",
      "nmpc_step.yaml");
  const Scenario& scenario = experiment->scenario("test");
  nlohmann::json statistics;
  for (auto _ : state) {
    // A fresh clone each episode: its statistics cover this episode alone.
    ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                    experiment->create_controller("nmpc"));
    benchmark::DoNotOptimize(loop.total_cost(scenario, 0, false));
    statistics = summarize_statistics(loop.controller().statistics());
  }
  const auto& times = statistics["solve_time_ms"];
  state.counters["median_ms"] = times["median"].get<double>();
  state.counters["p95_ms"] = times["p95"].get<double>();
  state.counters["max_ms"] = times["max"].get<double>();
  state.counters["iterations_per_step"] =
      statistics["iterations"].get<double>() / statistics["solves"].get<double>();
  state.counters["failures"] = statistics["failures"].get<double>();
}

// The default: the exact Lagrangian Hessian (docs/mpc.md#the-hessian).
void BM_NmpcStepPaperCstrN20(benchmark::State& state) {
  run_nmpc(state, "{horizon: 20}");
}
BENCHMARK(BM_NmpcStepPaperCstrN20)->Unit(benchmark::kMillisecond)->Iterations(3);

// The objective's Hessian alone: no second-order work, where it converges.
void BM_NmpcStepPaperCstrN20GaussNewton(benchmark::State& state) {
  run_nmpc(state, "{horizon: 20, hessian: gauss_newton}");
}
BENCHMARK(BM_NmpcStepPaperCstrN20GaussNewton)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace gs::bench

BENCHMARK_MAIN();
