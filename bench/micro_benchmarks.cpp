// Micro-benchmarks of the closed loop's parts, as issue 5 lists them: the CSTR right-hand side,
// one control interval per integrator method and tolerance, the CIRL network's forward pass, one
// CIRL closed-loop step and one fitness evaluation. They time, they do not test: run
//   build/bin/gainsched_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// and read the medians (docs/performance.md lists the figures and how they were taken).

#include <benchmark/benchmark.h>

#include <cstddef>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench_support.hpp"
#include "gainsched/config.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/network.hpp"
#include "gainsched/plugin.hpp"

namespace gs::bench {
namespace {

constexpr IntegrationMethod kMethods[] = {
    IntegrationMethod::cvode_bdf, IntegrationMethod::cvode_adams, IntegrationMethod::arkode_erk,
    IntegrationMethod::dopri5, IntegrationMethod::dp45};
constexpr double kTolerances[] = {1.5e-8, 1e-10};

// Steps of the paper's training scenario: three sub-episodes of 120 steps.
constexpr double kTrainingSteps = 360.0;

struct LoadedCstr {
  ConfigNode settings = ConfigNode::parse("{}", "bench");
  PluginLoader loader;
  PluginPtr<Plant> plant;
  LoadedCstr() {
    loader.add_directory(GAINSCHED_PLUGIN_DIR);
    plant = loader.create_plant("cstr", PlantArgs{settings});
  }
};

// One dx/dt of the CSTR plugin, through the single virtual call the integrators make, at an
// operating point of the paper's training scenario.
void cstr_rhs(benchmark::State& state) {
  const LoadedCstr cstr;
  const Plant& plant = *cstr.plant;
  std::vector<double> x{0.2, 0.65, 0.12, 372.5, 99.4};
  const std::vector<double> inputs{355.0, 103.5};
  const std::vector<double> disturbances{1.0};
  const std::vector<double> parameters = plant.default_parameters();
  const PlantInputs held{inputs, disturbances, parameters};
  std::vector<double> dxdt(plant.state_count());
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    plant.derivatives(0.0, x, held, dxdt);
    benchmark::DoNotOptimize(dxdt.data());
    benchmark::ClobberMemory();
  }
}

// One control interval (dt = 100/119, inputs held) of the CSTR, walking through the reference's
// open-loop input sequence: 119 intervals, then back to x0 with a reset() integrator, as a
// sub-episode of training would.
void control_interval(benchmark::State& state, IntegrationMethod method, double tol) {
  const LoadedCstr cstr;
  const Plant& plant = *cstr.plant;
  const auto rows = read_open_loop();
  const auto integrator = make_integrator(plant, settings_for(method, tol));
  const std::vector<double> x0 = plant.default_initial_state();
  std::vector<double> x = x0;
  std::vector<double> inputs(2);
  const std::vector<double> disturbances{1.0};
  const std::vector<double> parameters = plant.default_parameters();
  const PlantInputs held{inputs, disturbances, parameters};
  std::size_t k = 0;
  for (auto _ : state) {
    if (k == rows.size()) {
      k = 0;
      std::copy(x0.begin(), x0.end(), x.begin());
      integrator->reset();
    }
    inputs[0] = rows[k].tc;
    inputs[1] = rows[k].fin;
    integrator->advance(held, static_cast<double>(k) * kDt, kDt, x);
    benchmark::DoNotOptimize(x.data());
    ++k;
  }
}

// The CIRL policy network, 15 -> 16 -> 16 -> 6, relu then tanh, with the reference's weights.
void mlp_forward(benchmark::State& state) {
  std::ifstream in(source_path("examples/cstr_paper/policies/cirl_dist0.json"));
  NetworkShape shape;
  shape.hidden = {16, 16};
  Mlp network(15, shape, 6);
  network.load_json(nlohmann::json::parse(in));
  std::vector<double> input(15);
  for (std::size_t i = 0; i < input.size(); ++i)
    input[i] = 0.05 * static_cast<double>(i % 7) + 0.2;
  std::vector<double> output(6);
  for (auto _ : state) {
    benchmark::DoNotOptimize(input.data());
    network.forward(input, output);
    benchmark::DoNotOptimize(output.data());
    benchmark::ClobberMemory();
  }
}

// One CIRL closed-loop step (observation, network, PID layer, cost, integration over dt): the
// paper's training scenario with noise, 360 steps per iteration; per_step is the figure.
void cirl_closed_loop_step(benchmark::State& state, IntegrationMethod method, double tol) {
  const CirlSetup setup;
  const auto loop = setup.closed_loop(settings_for(method, tol));
  const Scenario& scenario = setup.experiment->scenario("training");
  for (auto _ : state)
    benchmark::DoNotOptimize(loop->total_cost(scenario, 0, true));
  state.counters["per_step"] = benchmark::Counter(
      kTrainingSteps, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// One fitness evaluation of training, as FitnessEvaluator runs it with the experiment's own
// integrator (the paper preset's): 3 noisy returns of the training scenario, 1080 steps.
void fitness_evaluation(benchmark::State& state) {
  const CirlSetup setup;
  const TrainingSpec spec = setup.experiment->training("cirl", "");
  FitnessEvaluator evaluator(*setup.experiment, "cirl", spec, 1);
  const Candidate candidate = setup.controller->parameters();
  for (auto _ : state)
    benchmark::DoNotOptimize(evaluator.evaluate_one(candidate, 0, 0));
  state.counters["per_step"] = benchmark::Counter(
      kTrainingSteps * static_cast<double>(spec.episodes),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(
      fmt::format("{} at rtol = {}, atol = {}", method_name(setup.experiment->integrator().method),
                  setup.experiment->integrator().rtol, setup.experiment->integrator().atol));
}

void register_all() {
  benchmark::RegisterBenchmark("cstr_rhs", cstr_rhs);
  for (const auto method : kMethods) {
    for (const double tol : kTolerances) {
      benchmark::RegisterBenchmark(
          fmt::format("control_interval/{}/{:g}", method_name(method), tol).c_str(),
          [method, tol](benchmark::State& state) { control_interval(state, method, tol); })
          ->Unit(benchmark::kMicrosecond);
    }
  }
  benchmark::RegisterBenchmark("mlp_forward/15-16-16-6", mlp_forward);
  for (const auto method : kMethods) {
    for (const double tol : kTolerances) {
      benchmark::RegisterBenchmark(
          fmt::format("cirl_closed_loop_step/{}/{:g}", method_name(method), tol).c_str(),
          [method, tol](benchmark::State& state) { cirl_closed_loop_step(state, method, tol); })
          ->Unit(benchmark::kMillisecond);
    }
  }
  benchmark::RegisterBenchmark("fitness_evaluation/cirl", fitness_evaluation)
      ->Unit(benchmark::kMillisecond);
}

}  // namespace
}  // namespace gs::bench

int main(int argc, char** argv) {
  gs::bench::register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
