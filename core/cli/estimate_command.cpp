// `gainsched analyze estimate EXPERIMENT --trajectory FILE [--estimator ekf] [--settings S.yaml]
// [--measure Cb,T,V] [--sensor-noise 0.01,0.5,0.1]`: an estimator replayed on a recorded
// trajectory (gainsched/engine/analysis/estimation_replay.hpp): trajectory.csv with a
// `<name>_hat` column per estimated variable (in place of the recorded ones of a loop that ran an
// estimator), and summary.json with the estimation error (RMSE and largest error per variable).
#include <cstdio>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "analyze_command.hpp"
#include "gainsched/config.hpp"
#include "gainsched/engine/analysis/estimation_replay.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/error.hpp"
#include "output.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

int analyze_estimate(const AnalyzeOptions& options) {
  if (options.trajectory.empty())
    throw ConfigError(
        "analyze estimate: --trajectory FILE is required (a recorded trajectory.csv)");
  const auto experiment = Experiment::load(options.experiment);
  EstimationRequest request;
  request.estimator = options.estimator;
  if (!options.settings.empty())
    request.settings = ConfigNode::load_file(options.settings);
  request.measurements = measurement_model(*experiment, options.measure, options.sensor_noise);
  request.seed = options.seed;
  request.scenario = options.scenario;
  const Trajectory recorded = read_trajectory_csv(options.trajectory);
  const fs::path out = options.out.empty()
                           ? default_output_folder(experiment->name(), "analyze-estimate")
                           : fs::path(options.out);
  const OutputClaim claim = prepare_output(out, {"trajectory.csv", "summary.json"}, options.force);
  EstimationReplay replay = replay_estimator(*experiment, recorded, request);
  replay.summary["experiment"] = options.experiment;
  replay.summary["trajectory"] = options.trajectory;
  replay.trajectory.write_csv(out / "trajectory.csv");
  write_file_atomically(out / "summary.json", replay.summary.dump(2) + "\n");
  if (replay.summary.contains("replaced_columns")) {
    std::printf("%s\n", fmt::format("replaced the recorded {} by this replay's estimates",
                                    fmt::join(replay.summary["replaced_columns"], ", "))
                            .c_str());
  }
  for (const auto& [name, error] : replay.summary["estimation_error"].items()) {
    std::printf("%s\n", fmt::format("{}: rmse {:.6g}, max error {:.6g}", name,
                                    error["rmse"].get<double>(), error["max_error"].get<double>())
                            .c_str());
  }
  std::printf("results in %s\n", out.string().c_str());
  return 0;
}

}  // namespace gs::cli
