#include "rollout_plots.hpp"

#include <cstdio>

#include <fmt/format.h>

#include "gainsched/engine/study/plots.hpp"

namespace gs::cli {

int draw_rollout_plots(const char* command, const Experiment& experiment,
                       const std::string& controller, const std::string& scenario,
                       const Trajectory& rollout, const std::filesystem::path& out) {
  std::string problem;
  const auto figures = write_rollout_plots(experiment, controller, scenario, rollout, out, problem);
  for (const auto& figure : figures)
    std::printf("%s\n", fmt::format("plot {}", figure.string()).c_str());
  if (problem.empty())
    return 0;
  // The trajectory and summary are written: only the figures asked for are missing.
  std::fprintf(stderr, "%s\n", fmt::format("{} --plot: {}", command, problem).c_str());
  return 1;
}

}  // namespace gs::cli
