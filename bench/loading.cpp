// How loading an experiment grows with its number of scenarios (issue 13, case 16: 20,000
// scenarios took 108 s, 40,000 never finished). Prints, per size, the wall time and the mapping
// entries ConfigNode visited: work per scenario must stay flat.
//
//   build/bin/gainsched_loading [max_scenarios]   (default limits::scenarios)

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "gainsched/config.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/limits.hpp"

namespace {

std::string experiment_with(std::size_t scenarios) {
  std::string text = R"(name: loading
plant: {plugin: first_order}
loop: {dt: 0.1, controlled: [x]}
controllers:
  p1:
    plugin: pid
    settings:
      loops: [{measured: x, input: u, kp: 0.7, tau_i: 0.5, tau_d: 0,
               bounds: {kp: [0, 3], tau_i: [0.05, 3], tau_d: [0, 0.5]}}]
    training: {optimizer: random_search, scenarios: [g0], evaluations: 10}
scenarios:
)";
  for (std::size_t i = 0; i < scenarios; ++i) {
    text += "  g" + std::to_string(i) +
            ":\n    steps: 10\n    setpoints: {x: " + std::to_string(i % 7) + "}\n";
  }
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t largest =
      argc > 1 ? std::strtoull(argv[1], nullptr, 10) : gs::limits::scenarios;
  std::printf("%10s %10s %12s %16s %20s\n", "scenarios", "bytes", "seconds", "entries visited",
              "entries per scenario");
  for (std::size_t n = largest / 8; n <= largest; n *= 2) {
    const std::string text = experiment_with(n);
    const std::uint64_t before = gs::config_entries_visited();
    const auto start = std::chrono::steady_clock::now();
    const auto experiment = gs::Experiment::parse(text, "loading.yaml");
    const std::chrono::duration<double> seconds = std::chrono::steady_clock::now() - start;
    const std::uint64_t visited = gs::config_entries_visited() - before;
    std::printf("%10zu %10zu %12.3f %16llu %20.1f\n", experiment->scenarios().size(), text.size(),
                seconds.count(), static_cast<unsigned long long>(visited),
                static_cast<double>(visited) / static_cast<double>(n));
    if (n == largest)
      break;
    if (n * 2 > largest)
      n = largest / 2;
  }
  return 0;
}
