// Drawing a plant per rollout must not slow a rollout measurably (issue 27): the reference's
// CIRL policy on the paper's 119-step normal test, noisy, once on the nominal plant and once on
// a plant drawn per rollout (UA, k0_AB and k0_BC, as examples/cstr_paper/robustness.yaml).
// Each benchmark iteration is one rollout, of a new seed (so a new plant).
//   taskset -c 0 build/bin/gainsched_rollout_drawing
#include <benchmark/benchmark.h>

#include <cstdint>

#include "bench_support.hpp"

namespace gs::bench {
namespace {

std::unique_ptr<Experiment> drawn_experiment() {
  return Experiment::parse(R"(name: rollout_drawing
preset: paper
scenarios:
  test_sampled:
    steps: 119
    setpoints:
      Cb: {blocks: [0.075, 0.45, 0.725], block_steps: 40}
      V: 100
    parameters:
      UA: {uniform: {low: 40000, high: 60000}}
      k0_AB: {relative: 0.1}
      k0_BC: {relative: 0.1}
controllers:  # required by an experiment file; the rollouts run setup's CIRL policy
  pid:
    plugin: pid
    settings:
      loops: [{measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
               bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}]
)",
                           "rollout_drawing.yaml");
}

void run_rollouts(benchmark::State& state, const char* scenario_name) {
  const CirlSetup setup;
  const auto experiment = drawn_experiment();
  const Scenario& scenario = experiment->scenario(scenario_name);
  const auto loop = setup.closed_loop(setup.experiment->integrator());
  std::uint64_t seed = 0;
  const double cpu = thread_cpu_seconds();
  for (auto _ : state)
    benchmark::DoNotOptimize(loop->total_cost(scenario, seed++, true));
  state.counters["cpu_per_rollout_ms"] =
      1e3 * (thread_cpu_seconds() - cpu) / static_cast<double>(state.iterations());
}

void BM_RolloutNominalPlant(benchmark::State& state) {
  run_rollouts(state, "test");
}
void BM_RolloutDrawnPlant(benchmark::State& state) {
  run_rollouts(state, "test_sampled");
}
BENCHMARK(BM_RolloutNominalPlant)->Unit(benchmark::kMillisecond)->Iterations(200);
BENCHMARK(BM_RolloutDrawnPlant)->Unit(benchmark::kMillisecond)->Iterations(200);

}  // namespace
}  // namespace gs::bench

BENCHMARK_MAIN();
