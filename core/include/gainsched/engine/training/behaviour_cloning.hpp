#pragma once
// Behavioural cloning: a warm start for a policy network that outputs PID gains (cirl). The
// teacher, any controller whose signals are PID gains under the student's gain names (a
// `gain_table`, a `pid`), is run closed loop on the student's training scenarios; at every step
// the student's observation features and the teacher's gains are recorded. The network is then
// fitted, by full-batch Adam (Kingma and Ba 2015) on the mean squared gain error scaled by each
// gain's bound width, through its own output mapping (NetworkGainPolicy: tanh or clamp, then the
// bounds), and the fitted weights become a starting point of the training's search, as with
// `start: configured`.
//
// Written in a controller's training section:
//   start: cloned
//   teacher: designed_simc_pi            # a controller of the experiment
//   cloning: {iterations: 2000, learning_rate: 0.01, initial_range: 0.1}   # optional
//
// Deterministic: the teacher's episodes are seeded by derive_seed(training seed, {kCloningStream,
// episode, scenario}) and the initial weights (uniform in +-initial_range) by the training seed,
// and the fit runs on one thread, so the cloned weights depend on the seed alone.
//
// The fit error is measured independently of the fit: the student controller itself, with the
// cloned weights, is run beside the teacher along the teacher's trajectories, and its gains are
// compared with the teacher's (compare_with_teacher).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/config.hpp"

namespace gs {

class Controller;
class Experiment;
struct TrainingSpec;

/// Tags the teacher's episodes' seeds, so they never coincide with a training evaluation's.
inline constexpr std::uint64_t kCloningStream = 0x636c6f6e696e67ULL;  // "cloning"

/// `start: cloned` and its settings.
struct CloningSpec {
  std::string teacher;
  /// Where `teacher` was written, for messages.
  ConfigNode where = ConfigNode::parse("{}", "(no teacher)");
  /// Where the teacher data's size is set, for its limit's message: `episodes` (of the budget
  /// when one is applied), else `teacher`.
  ConfigNode size_where = ConfigNode::parse("{}", "(no teacher)");
  std::size_t iterations = 2000;
  double learning_rate = 0.01;
  /// The initial weights are uniform in [-initial_range, initial_range].
  double initial_range = 0.1;
};

/// One gain's error, student against teacher, relative to `scale`: the teacher's range of that
/// gain over the recorded steps, or the student's bound width when the teacher holds it constant
/// (a range below 1e-6 of that width).
struct GainFitError {
  std::string gain;
  double scale = 0.0;
  double rms = 0.0;
  double max = 0.0;
};

struct CloningReport {
  std::string teacher;
  std::size_t samples = 0;  ///< steps recorded along the teacher's trajectories
  std::size_t iterations = 0;
  /// The fitted loss: mean over steps and gains of ((student - teacher) / bound width)^2.
  double initial_loss = 0.0;
  double final_loss = 0.0;
  /// Measured through the student controller with the cloned weights.
  std::vector<GainFitError> gains;

  double worst_rms() const;
  double worst_max() const;
};

nlohmann::json to_json(const CloningReport& report);
CloningReport cloning_report_from_json(const nlohmann::json& json);
/// "cloned from 'teacher' on N steps: kp_Cb rms 0.012 max 0.05 of its range, ..." (one line).
std::string describe(const CloningReport& report);

/// ConfigError at training.cloning->where (naming the key and the value) unless `teacher` is
/// another controller of the experiment whose signals include every gain of `student`, and
/// `student` outputs its gains through a network (NetworkGainPolicy); and at its size_where
/// when the teacher data (training.episodes x the training scenarios' steps x
/// cloning_step_bytes) is more than limits::cloning_dataset_bytes, before anything is recorded.
void check_cloning(const Experiment& experiment, const std::string& student,
                   const TrainingSpec& training);

/// Bytes that recording and fitting take per teacher step for `student` (a NetworkGainPolicy):
/// its features, the teacher's and its gains as recorded, their copies in the fit, and the
/// network's activations and back-propagated errors at every layer.
std::size_t cloning_step_bytes(const Controller& student);

struct ClonedPolicy {
  std::vector<double> parameters;  ///< the student's parameter vector, within its box
  CloningReport report;
};

/// Records the teacher on the scenarios of `training` (training.episodes noisy episodes of each,
/// with noise when training.noise) and fits `student`'s network to its gains.
ClonedPolicy clone_teacher(const Experiment& experiment, const std::string& student,
                           const TrainingSpec& training);

/// The gains of `student` (a controller of the experiment with the given parameters) against
/// the teacher's, along the teacher's own trajectories on the scenarios of `training`.
std::vector<GainFitError> compare_with_teacher(const Experiment& experiment,
                                               const std::string& student,
                                               const std::vector<double>& parameters,
                                               const TrainingSpec& training);

}  // namespace gs
