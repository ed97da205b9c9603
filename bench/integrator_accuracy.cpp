// Accuracy next to speed, for choosing an integrator: every method and tolerance integrates the
// reference's open-loop input sequence (tests/reference/cirl-cstr/cstr_open_loop.csv, 119
// intervals) from x0 and is compared with the reference's states after every step, with the
// metric of tests/plants/cstr/cstr_plant_test.cpp (relative error, absolute below 1e-3). Prints a
// Markdown table: max relative error, median microseconds per interval over `repeats` runs, and
// right-hand-side and Jacobian evaluations per interval.
//
//   build/bin/gainsched_integrator_accuracy [repeats]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench_support.hpp"
#include "gainsched/config.hpp"
#include "gainsched/plugin.hpp"

namespace gs::bench {
namespace {

// The CSTR plugin behind a counter of derivative and Jacobian calls, declaring the same
// variables so integrators see the same plant.
class CountingPlant final : public Plant {
 public:
  explicit CountingPlant(const Plant& inner) : inner_(inner) {
    for (const auto& s : inner.states())
      declare_state(s);
    for (const auto& u : inner.inputs())
      declare_input(u);
    for (const auto& d : inner.disturbances())
      declare_disturbance(d);
    for (const auto& p : inner.parameters())
      declare_parameter(p);
  }
  std::string_view time_unit() const override { return inner_.time_unit(); }
  void derivatives(double t, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    ++derivative_calls;
    inner_.derivatives(t, x, held, dxdt);
  }
  bool has_jacobian() const override { return inner_.has_jacobian(); }
  void jacobian(double t, std::span<const double> x, const PlantInputs& held,
                std::span<double> dfdx) const override {
    ++jacobian_calls;
    inner_.jacobian(t, x, held, dfdx);
  }
  mutable std::size_t derivative_calls = 0;
  mutable std::size_t jacobian_calls = 0;

 private:
  const Plant& inner_;
};

struct Run {
  double worst = 0.0;
  double seconds = 0.0;
};

Run run_open_loop(const Plant& plant, Integrator& integrator,
                  const std::vector<OpenLoopRow>& rows) {
  const std::vector<double> disturbances{1.0};
  const std::vector<double> parameters = plant.default_parameters();
  std::vector<double> inputs(2);
  std::vector<double> x = plant.default_initial_state();
  const PlantInputs held{inputs, disturbances, parameters};
  integrator.reset();
  Run run;
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    inputs[0] = rows[k].tc;
    inputs[1] = rows[k].fin;
    integrator.advance(held, static_cast<double>(k) * kDt, kDt, x);
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double expected = rows[k].state[i];
      run.worst =
          std::max(run.worst, std::abs(x[i] - expected) / std::max(std::abs(expected), 1e-3));
    }
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

int main_impl(int repeats) {
  const ConfigNode settings = ConfigNode::parse("{}", "bench");
  PluginLoader loader;
  loader.add_directory(GAINSCHED_PLUGIN_DIR);
  const auto cstr = loader.create_plant("cstr", PlantArgs{settings});
  const CountingPlant plant(*cstr);
  const auto rows = read_open_loop();
  const double intervals = static_cast<double>(rows.size());

  std::printf(
      "| method | rtol = atol | max relative error | us per interval (median of %d) |"
      " f per interval | J per interval |\n",
      repeats);
  std::printf("|---|---|---|---|---|---|\n");
  for (const auto& name : method_names()) {
    IntegrationMethod method{};
    for (const auto candidate :
         {IntegrationMethod::cvode_bdf, IntegrationMethod::cvode_adams,
          IntegrationMethod::arkode_erk, IntegrationMethod::dopri5, IntegrationMethod::dp45}) {
      if (method_name(candidate) == name)
        method = candidate;
    }
    for (const double tol : {1e-6, 1.5e-8, 1e-10}) {
      // Counted through the wrapper, timed on the plugin itself (the wrapper adds a call).
      const auto counted = make_integrator(plant, settings_for(method, tol));
      plant.derivative_calls = 0;
      plant.jacobian_calls = 0;
      const Run first = run_open_loop(plant, *counted, rows);
      const double f_calls = static_cast<double>(plant.derivative_calls) / intervals;
      const double j_calls = static_cast<double>(plant.jacobian_calls) / intervals;
      const auto timed = make_integrator(*cstr, settings_for(method, tol));
      std::vector<double> seconds;
      for (int r = 0; r < repeats; ++r)
        seconds.push_back(run_open_loop(*cstr, *timed, rows).seconds);
      std::nth_element(seconds.begin(), seconds.begin() + repeats / 2, seconds.end());
      const double us = seconds[static_cast<std::size_t>(repeats / 2)] / intervals * 1e6;
      std::printf("| %s | %g | %.2e | %.2f | %.1f | %.2f |\n", name.c_str(), tol, first.worst, us,
                  f_calls, j_calls);
    }
  }
  return 0;
}

}  // namespace
}  // namespace gs::bench

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 201;
  return gs::bench::main_impl(repeats);
}
