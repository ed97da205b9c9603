#pragma once
// The estimator conformance checks: any estimator plugin, run on a recorded or simulated
// trajectory, must give the same estimates for the same seed, and clones of one estimator run on
// two std::threads at once must agree bit for bit with a run on one thread. Each check returns
// ::testing::AssertionResult, for use in any GoogleTest (docs/plugins.md#estimators).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "gainsched/estimator.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/random.hpp"

namespace gs::conformance {

/// What an estimator is driven with: per control interval k, the measurement y_k and the inputs
/// u_k applied after it.
struct EstimatorRun {
  std::vector<double> initial_state;  ///< the prior given to reset()
  double dt = 1.0;
  std::vector<std::vector<double>> measurements;
  std::vector<std::vector<double>> inputs;
};

/// `steps` intervals of `plant` from its default initial state under random inputs inside their
/// bounds (held for 5 intervals each), measured through `measured` with seeded gaussian noise:
/// a run any estimator of that plant can be checked on.
inline EstimatorRun simulated_estimator_run(const Plant& plant, const MeasurementModel& measured,
                                            const IntegratorSettings& integrator, double dt,
                                            std::size_t steps, std::uint64_t seed) {
  EstimatorRun run;
  run.dt = dt;
  run.initial_state = plant.default_initial_state();
  std::vector<double> x = run.initial_state;
  std::vector<double> u = plant.nominal_inputs();
  const std::vector<double> d = plant.nominal_disturbances();
  const std::vector<double> p = plant.default_parameters();
  Random random(derive_seed(seed, {1}));
  const auto stepper = make_integrator(plant, integrator);
  for (std::size_t k = 0; k < steps; ++k) {
    std::vector<double> y(measured.size());
    for (std::size_t j = 0; j < y.size(); ++j)
      y[j] = x[measured.states[j]] + measured.noise_std[j] * random.normal();
    run.measurements.push_back(y);
    if (k % 5 == 0) {
      for (std::size_t i = 0; i < u.size(); ++i) {
        const auto& info = plant.inputs()[i];
        u[i] = info.nominal + 0.1 * (info.upper - info.lower) * random.uniform(-1.0, 1.0);
        u[i] = std::clamp(u[i], info.lower, info.upper);
      }
    }
    run.inputs.push_back(u);
    stepper->advance(PlantInputs{u, d, p}, static_cast<double>(k) * dt, dt, x);
  }
  return run;
}

/// Every estimate after each update(), concatenated: reset(initial_state, seed), then per
/// interval update(y_k) and predict(t_k, u_k).
inline std::vector<double> run_estimator(Estimator& estimator, const EstimatorRun& run,
                                         std::uint64_t seed) {
  estimator.reset(run.initial_state, seed);
  std::vector<double> estimates;
  for (std::size_t k = 0; k < run.measurements.size(); ++k) {
    estimator.update(run.measurements[k]);
    const auto z = estimator.estimate();
    estimates.insert(estimates.end(), z.begin(), z.end());
    estimator.predict(static_cast<double>(k) * run.dt, run.inputs[k]);
  }
  return estimates;
}

/// The position of the first difference of two runs' estimates, for messages.
inline std::string first_difference(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size())
    return "sizes " + std::to_string(a.size()) + " and " + std::to_string(b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] != b[i] && !(a[i] != a[i] && b[i] != b[i]))
      return "value " + std::to_string(i) + ": " + std::to_string(a[i]) + " vs " +
             std::to_string(b[i]);
  }
  return "";
}

/// Two clones of `prototype`, one after the other, with the same seed, and a clone run twice:
/// the same estimates, bit for bit.
inline ::testing::AssertionResult same_seed_same_estimates(const Estimator& prototype,
                                                           const EstimatorRun& run,
                                                           std::uint64_t seed) {
  auto first = prototype.clone();
  auto second = prototype.clone();
  const auto a = run_estimator(*first, run, seed);
  const auto b = run_estimator(*second, run, seed);
  const auto again = run_estimator(*first, run, seed);
  if (const auto d = first_difference(a, b); !d.empty())
    return ::testing::AssertionFailure() << "two clones, same seed, differ at " << d;
  if (const auto d = first_difference(a, again); !d.empty())
    return ::testing::AssertionFailure() << "one clone reset and run again differs at " << d;
  return ::testing::AssertionSuccess();
}

/// Two clones run at once on two std::threads, each equal bit for bit to a run on this thread.
inline ::testing::AssertionResult clones_agree_across_threads(const Estimator& prototype,
                                                              const EstimatorRun& run,
                                                              std::uint64_t seed) {
  auto serial = prototype.clone();
  const auto expected = run_estimator(*serial, run, seed);
  std::unique_ptr<Estimator> clones[2] = {prototype.clone(), prototype.clone()};
  std::vector<double> results[2];
  {
    std::jthread a([&] { results[0] = run_estimator(*clones[0], run, seed); });
    std::jthread b([&] { results[1] = run_estimator(*clones[1], run, seed); });
  }
  for (int t = 0; t < 2; ++t) {
    if (const auto d = first_difference(expected, results[t]); !d.empty()) {
      return ::testing::AssertionFailure()
             << "the clone on thread " << t << " differs from the serial run at " << d;
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace gs::conformance
