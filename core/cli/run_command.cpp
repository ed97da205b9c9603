#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "commands.hpp"
#include "gainsched/error.hpp"
#include "gainsched/experiment.hpp"
#include "gainsched/study.hpp"
#include "output.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

int run(const RunOptions& options) {
  const auto experiment = Experiment::load(options.experiment);
  const auto section = experiment->document().find("run");
  if (!section) {
    throw ConfigError(fmt::format("{}: the experiment has no run section (which controllers, "
                                  "test scenarios, seeds and reps to compare)",
                                  options.experiment));
  }
  StudyPlan plan = parse_study_plan(*section, *experiment);
  if (options.seeds) plan.seeds = *options.seeds;
  plan.budget = options.budget;
  const fs::path out = options.out.empty()
                           ? fs::path("results") / experiment->name() /
                                 (options.budget.empty() ? std::string("run")
                                                         : fmt::format("run-{}", options.budget))
                           : fs::path(options.out);
  for (const auto& name : plan.controllers) {
    // A misspelt budget is refused before anything is created or trained.
    if (experiment->controller_spec(name).training) experiment->training(name, plan.budget);
  }
  prepare_output(out, {"summary.json", "summary.md"}, options.force);

  const auto log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  log(fmt::format("{}: {} controller(s), {} seed(s), {} test scenario(s) x {} rollout(s){}",
                  experiment->name(), plan.controllers.size(), plan.seeds,
                  plan.test_scenarios.size(), plan.reps,
                  plan.budget.empty() ? std::string() : fmt::format(", budget '{}'", plan.budget)));
  const StudyResult result = run_study(*experiment, plan, options.threads, log);
  write_study(*experiment, result, out, log);

  std::FILE* table = std::fopen((out / "summary.md").c_str(), "r");
  if (table) {
    char line[4096];
    while (std::fgets(line, sizeof line, table)) {
      if (line[0] == '|') std::fputs(line, stdout);
      if (std::string(line).rfind("Training:", 0) == 0) break;
    }
    std::fclose(table);
  }
  std::printf("results in %s (summary.md, summary.json, plots/, trajectories/, policies/)\n",
              out.string().c_str());
  return 0;
}

}  // namespace gs::cli
