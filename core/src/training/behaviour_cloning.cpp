#include "gainsched/engine/training/behaviour_cloning.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <Eigen/Core>

#include "gainsched/activation.hpp"
#include "gainsched/crash_report.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/network_gain_policy.hpp"
#include "gainsched/optimizer.hpp"
#include "gainsched/random.hpp"

namespace gs {

namespace {

using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A teacher's gain whose range is below this fraction of the student's bound width is constant.
constexpr double kConstantGain = 1e-6;

const NetworkGainPolicy* network_gain_policy(const Controller& controller) {
  return dynamic_cast<const NetworkGainPolicy*>(&controller);
}

// Where each of the student's gains is among the teacher's signals; empty names the missing ones.
std::vector<std::size_t> teacher_gain_indices(const std::vector<std::string>& student_gains,
                                              const std::vector<std::string>& teacher_signals,
                                              std::vector<std::string>& missing) {
  std::vector<std::size_t> indices;
  for (const auto& gain : student_gains) {
    const auto found = std::find(teacher_signals.begin(), teacher_signals.end(), gain);
    if (found == teacher_signals.end())
      missing.push_back(gain);
    else
      indices.push_back(static_cast<std::size_t>(found - teacher_signals.begin()));
  }
  return indices;
}

// The teacher drives the loop; at every step, before it computes, the student sees the same
// observation: its features and its own gains are recorded, then the teacher's gains. The rows
// are reserved for the whole recording, so compute() only appends within capacity.
class TeacherRecorder final : public Controller {
 public:
  struct Rows {
    std::vector<double> features;  // step-major
    std::vector<double> teacher;   // step-major, the student's gain order
    std::vector<double> student;
    std::size_t steps = 0;
  };

  TeacherRecorder(PluginPtr<Controller> teacher, PluginPtr<Controller> student,
                  std::vector<std::size_t> teacher_indices, std::size_t steps, Rows& rows)
      : teacher_(std::move(teacher)),
        student_(std::move(student)),
        policy_(network_gain_policy(*student_)),
        teacher_indices_(std::move(teacher_indices)),
        rows_(rows) {
    feature_row_.assign(policy_->features().size(), 0.0);
    rows_.features.reserve(steps * feature_row_.size());
    rows_.teacher.reserve(steps * teacher_indices_.size());
    rows_.student.reserve(steps * teacher_indices_.size());
  }

  std::unique_ptr<Controller> clone() const override {
    throw Error("the behavioural cloning recorder is not meant to be cloned");
  }
  std::size_t history_depth() const override {
    return std::max(teacher_->history_depth(), student_->history_depth());
  }
  void reset() override {
    teacher_->reset();
    call_student("reset()", [&] { student_->reset(); });
  }
  void compute(const Observation& observation, std::span<double> inputs) override {
    policy_->features().compute(observation, feature_row_);
    rows_.features.insert(rows_.features.end(), feature_row_.begin(), feature_row_.end());
    if (student_inputs_.size() != inputs.size())
      student_inputs_.resize(inputs.size());  // once: the loop's input count never changes
    std::copy(inputs.begin(), inputs.end(), student_inputs_.begin());
    call_student("compute()", [&] { student_->compute(observation, student_inputs_); });
    const auto student_gains = student_->signals();
    rows_.student.insert(
        rows_.student.end(), student_gains.begin(),
        student_gains.begin() + static_cast<std::ptrdiff_t>(teacher_indices_.size()));
    teacher_->compute(observation, inputs);
    const auto signals = teacher_->signals();
    for (const std::size_t index : teacher_indices_)
      rows_.teacher.push_back(signals[index]);
    ++rows_.steps;
  }
  std::vector<std::string> signal_names() const override { return teacher_->signal_names(); }
  std::span<const double> signals() const override { return teacher_->signals(); }
  ParameterSpace parameter_space() const override { return teacher_->parameter_space(); }
  std::vector<double> parameters() const override { return teacher_->parameters(); }
  void set_parameters(std::span<const double> values) override { teacher_->set_parameters(values); }

 private:
  template <class Call>
  void call_student(const char* what, Call&& call) {
    try {
      const PluginCallScope scope(student_.site(), what);
      call();
    } catch (const std::exception& e) {
      throw PluginFailure(fmt::format("{} (the student of behavioural cloning) failed in {}: {}",
                                      student_.site().label(), what, e.what()));
    }
  }

  PluginPtr<Controller> teacher_;
  PluginPtr<Controller> student_;
  const NetworkGainPolicy* policy_;
  std::vector<std::size_t> teacher_indices_;
  Rows& rows_;
  std::vector<double> feature_row_;
  std::vector<double> student_inputs_;
};

// Runs the teacher on the training scenarios, the student (with `parameters`, when given)
// beside it.
TeacherRecorder::Rows record_teacher(const Experiment& experiment, const std::string& student,
                                     const std::vector<double>* parameters,
                                     const TrainingSpec& training) {
  const CloningSpec& cloning = *training.cloning;
  PluginPtr<Controller> student_controller = experiment.create_controller(student);
  if (parameters)
    student_controller->set_parameters(*parameters);
  PluginPtr<Controller> teacher = experiment.create_controller(cloning.teacher);
  std::vector<std::string> missing;
  const auto* policy = network_gain_policy(*student_controller);
  std::vector<std::size_t> indices =
      teacher_gain_indices(policy->gain_names(), teacher->signal_names(), missing);
  std::size_t steps = 0;
  for (const auto& name : training.scenarios)
    steps += experiment.scenario(name).total_steps() * training.episodes;

  TeacherRecorder::Rows rows;
  // The loop names the teacher's plugin in its messages, and keeps its library loaded.
  const PluginPtr<Controller> teacher_site = teacher.adopt<Controller>(nullptr);
  auto recorder = std::make_unique<TeacherRecorder>(
      std::move(teacher), std::move(student_controller), std::move(indices), steps, rows);
  ClosedLoop loop(experiment.plant(), experiment.loop(), experiment.integrator(),
                  teacher_site.adopt<Controller>(std::move(recorder)));
  loop.set_estimator(experiment.create_estimator(cloning.teacher),
                     experiment.estimator_measurements());
  for (std::size_t episode = 0; episode < training.episodes; ++episode) {
    for (std::size_t s = 0; s < training.scenarios.size(); ++s) {
      const std::uint64_t seed = derive_seed(training.seed, {kCloningStream, episode, s});
      loop.run(experiment.scenario(training.scenarios[s]), seed, training.noise);
    }
  }
  return rows;
}

// The network over a batch, with the gradient of the loss by backpropagation, in Mlp's flat
// parameter layout (layer by layer, weights row-major out x in, then biases).
class BatchFit {
 public:
  BatchFit(const Mlp& network, std::span<const double> low, std::span<const double> high,
           const TeacherRecorder::Rows& rows)
      : sizes_(network.sizes()),
        hidden_(network.shape().activation),
        output_(network.shape().output_activation),
        low_(low.begin(), low.end()),
        high_(high.begin(), high.end()),
        samples_(rows.steps) {
    const auto n = static_cast<Eigen::Index>(samples_);
    input_ = Eigen::Map<const Matrix>(rows.features.data(), n,
                                      static_cast<Eigen::Index>(sizes_.front()));
    target_ =
        Eigen::Map<const Matrix>(rows.teacher.data(), n, static_cast<Eigen::Index>(sizes_.back()));
    for (std::size_t layer = 0; layer + 1 < sizes_.size(); ++layer) {
      offsets_.push_back(offset_);
      offset_ += sizes_[layer + 1] * (sizes_[layer] + 1);
      values_.emplace_back(n, static_cast<Eigen::Index>(sizes_[layer + 1]));
    }
  }

  // The loss at `parameters`, and its gradient into `gradient`.
  double loss(std::span<const double> parameters, std::span<double> gradient) {
    const std::size_t layers = values_.size();
    for (std::size_t layer = 0; layer < layers; ++layer) {
      const Matrix& from = layer == 0 ? input_ : values_[layer - 1];
      Matrix& to = values_[layer];
      to.noalias() = from * weight(parameters, layer).transpose();
      to.rowwise() += bias(parameters, layer).transpose();
      const Activation activation = layer + 1 == layers ? output_ : hidden_;
      to = to.unaryExpr([activation](double z) { return activate(activation, z); });
    }
    // Outputs a -> gains low + (clamp(a) + 1)/2 (high - low); the loss is the mean of
    // ((gain - target) / (high - low))^2 = ((clamp(a) + 1)/2 - (target - low)/(high - low))^2.
    Matrix& out = values_.back();
    Matrix delta(out.rows(), out.cols());
    const double norm = 1.0 / static_cast<double>(out.rows() * out.cols());
    double total = 0.0;
    for (Eigen::Index r = 0; r < out.rows(); ++r) {
      for (Eigen::Index c = 0; c < out.cols(); ++c) {
        const auto g = static_cast<std::size_t>(c);
        const double a = out(r, c);
        const double clamped = std::clamp(a, -1.0, 1.0);
        const double error =
            (clamped + 1.0) / 2.0 - (target_(r, c) - low_[g]) / (high_[g] - low_[g]);
        total += error * error;
        const double through_clamp = a > -1.0 && a < 1.0 ? 1.0 : 0.0;
        delta(r, c) = norm * error * through_clamp * activation_slope(output_, a);
      }
    }
    for (std::size_t layer = layers; layer-- > 0;) {
      const Matrix& from = layer == 0 ? input_ : values_[layer - 1];
      weight_gradient(gradient, layer).noalias() = delta.transpose() * from;
      bias_gradient(gradient, layer) = delta.colwise().sum().transpose();
      if (layer == 0)
        break;
      Matrix back = delta * weight(parameters, layer);
      for (Eigen::Index r = 0; r < back.rows(); ++r) {
        for (Eigen::Index c = 0; c < back.cols(); ++c)
          back(r, c) *= activation_slope(hidden_, from(r, c));
      }
      delta = std::move(back);
    }
    return total * norm;
  }

  std::size_t parameter_count() const { return offset_; }

 private:
  Eigen::Map<const Matrix> weight(std::span<const double> p, std::size_t layer) const {
    return {p.data() + offsets_[layer], rows(layer), columns(layer)};
  }
  Eigen::Map<const Eigen::VectorXd> bias(std::span<const double> p, std::size_t layer) const {
    return {p.data() + offsets_[layer] + sizes_[layer + 1] * sizes_[layer], rows(layer)};
  }
  Eigen::Map<Matrix> weight_gradient(std::span<double> g, std::size_t layer) const {
    return {g.data() + offsets_[layer], rows(layer), columns(layer)};
  }
  Eigen::Map<Eigen::VectorXd> bias_gradient(std::span<double> g, std::size_t layer) const {
    return {g.data() + offsets_[layer] + sizes_[layer + 1] * sizes_[layer], rows(layer)};
  }
  Eigen::Index rows(std::size_t layer) const {
    return static_cast<Eigen::Index>(sizes_[layer + 1]);
  }
  Eigen::Index columns(std::size_t layer) const { return static_cast<Eigen::Index>(sizes_[layer]); }

  std::vector<std::size_t> sizes_;
  Activation hidden_;
  Activation output_;
  std::vector<double> low_;
  std::vector<double> high_;
  std::size_t samples_;
  Matrix input_;
  Matrix target_;
  std::vector<std::size_t> offsets_;
  std::size_t offset_ = 0;
  std::vector<Matrix> values_;  // each layer's activations, sample-major
};

std::vector<GainFitError> fit_errors(const std::vector<std::string>& names,
                                     std::span<const double> low, std::span<const double> high,
                                     const TeacherRecorder::Rows& rows) {
  const std::size_t gains = names.size();
  std::vector<GainFitError> errors;
  for (std::size_t g = 0; g < gains; ++g) {
    double smallest = std::numeric_limits<double>::infinity();
    double largest = -smallest;
    double squares = 0.0;
    double worst = 0.0;
    for (std::size_t k = 0; k < rows.steps; ++k) {
      const double teacher = rows.teacher[k * gains + g];
      smallest = std::min(smallest, teacher);
      largest = std::max(largest, teacher);
      const double error = std::abs(rows.student[k * gains + g] - teacher);
      squares += error * error;
      worst = std::max(worst, error);
    }
    GainFitError error;
    error.gain = names[g];
    // A teacher that holds a gain (to rounding: a designed table's V loop varies by 1e-13) has
    // no range to be relative to; the student's bound width is the scale it is searched on.
    const double width = high[g] - low[g];
    error.scale = largest - smallest > kConstantGain * width ? largest - smallest : width;
    error.rms = std::sqrt(squares / static_cast<double>(std::max<std::size_t>(rows.steps, 1))) /
                error.scale;
    error.max = worst / error.scale;
    errors.push_back(error);
  }
  return errors;
}

}  // namespace

double CloningReport::worst_rms() const {
  double worst = 0.0;
  for (const auto& gain : gains)
    worst = std::max(worst, gain.rms);
  return worst;
}

double CloningReport::worst_max() const {
  double worst = 0.0;
  for (const auto& gain : gains)
    worst = std::max(worst, gain.max);
  return worst;
}

nlohmann::json to_json(const CloningReport& report) {
  nlohmann::json gains = nlohmann::json::array();
  for (const auto& gain : report.gains) {
    gains.push_back({{"gain", gain.gain},
                     {"scale", exact_json(gain.scale)},
                     {"rms", exact_json(gain.rms)},
                     {"max", exact_json(gain.max)}});
  }
  return {{"teacher", report.teacher},
          {"samples", report.samples},
          {"iterations", report.iterations},
          {"initial_loss", exact_json(report.initial_loss)},
          {"final_loss", exact_json(report.final_loss)},
          {"gains", std::move(gains)}};
}

CloningReport cloning_report_from_json(const nlohmann::json& json) {
  CloningReport report;
  report.teacher = json.at("teacher").get<std::string>();
  report.samples = json.at("samples").get<std::size_t>();
  report.iterations = json.at("iterations").get<std::size_t>();
  report.initial_loss = exact_double(json.at("initial_loss"), "cloning initial_loss");
  report.final_loss = exact_double(json.at("final_loss"), "cloning final_loss");
  for (const auto& gain : json.at("gains")) {
    report.gains.push_back(GainFitError{
        gain.at("gain").get<std::string>(), exact_double(gain.at("scale"), "cloning scale"),
        exact_double(gain.at("rms"), "cloning rms"), exact_double(gain.at("max"), "cloning max")});
  }
  return report;
}

std::string describe(const CloningReport& report) {
  std::vector<std::string> gains;
  for (const auto& gain : report.gains)
    gains.push_back(fmt::format("{} {:.3g}/{:.3g}", gain.gain, gain.rms, gain.max));
  return fmt::format(
      "cloned from '{}' on {} steps ({} iterations, loss {:.3g} -> {:.3g}); error rms/max "
      "relative to the teacher's range: {}",
      report.teacher, report.samples, report.iterations, report.initial_loss, report.final_loss,
      fmt::join(gains, ", "));
}

std::size_t cloning_step_bytes(const Controller& student) {
  const NetworkGainPolicy* policy = network_gain_policy(student);
  if (!policy)
    return 0;
  const std::size_t features = policy->features().size();
  const std::size_t gains = policy->gain_names().size();
  std::size_t widths = 0;  // every layer's outputs, the gains' last
  const auto sizes = policy->network().sizes();
  for (std::size_t layer = 1; layer < sizes.size(); ++layer)
    widths += sizes[layer];
  // Recorded: features, teacher's and student's gains; in the fit: the features and the
  // teacher's gains again, and per layer its activations and its back-propagated error.
  return sizeof(double) * (2 * features + 3 * gains + 2 * widths);
}

void check_cloning(const Experiment& experiment, const std::string& student,
                   const TrainingSpec& training) {
  const CloningSpec& spec = *training.cloning;
  const ConfigNode& where = spec.where;
  std::vector<std::string> names;
  for (const auto& controller : experiment.controllers())
    names.push_back(controller.name);
  if (std::find(names.begin(), names.end(), spec.teacher) == names.end()) {
    const std::string nearest = nearest_name(spec.teacher, names);
    where.fail(fmt::format("no controller named '{}' to clone{} (controllers: {})", spec.teacher,
                           nearest.empty() ? "" : fmt::format("; did you mean '{}'?", nearest),
                           fmt::join(names, ", ")));
  }
  if (spec.teacher == student) {
    where.fail(
        fmt::format("'{}' cannot be its own teacher: name another controller that "
                    "outputs PID gains (a gain_table, a pid)",
                    spec.teacher));
  }
  const PluginPtr<Controller> learner = experiment.create_controller(student);
  const NetworkGainPolicy* policy = network_gain_policy(*learner);
  if (!policy) {
    where.fail(
        fmt::format("start: cloned needs a controller whose network outputs PID gains "
                    "(plugin cirl); '{}' (plugin '{}') is not one",
                    student, learner.plugin_name()));
  }
  const PluginPtr<Controller> teacher = experiment.create_controller(spec.teacher);
  std::vector<std::string> missing;
  (void)teacher_gain_indices(policy->gain_names(), teacher->signal_names(), missing);
  if (!missing.empty()) {
    where.fail(fmt::format(
        "teacher '{}' (plugin '{}') is not a controller of PID gains for '{}': its signals "
        "lack {} (expected every gain of the student: {})",
        spec.teacher, teacher.plugin_name(), student, fmt::join(missing, ", "),
        fmt::join(policy->gain_names(), ", ")));
  }
  // The teacher data's size, compared without overflow: steps (at most limits::scenarios x
  // limits::episode_steps) x episodes fits 64 bits, x the bytes of a step need not.
  std::uint64_t steps = 0;
  for (const auto& name : training.scenarios)
    steps += experiment.scenario(name).total_steps();
  const std::uint64_t recorded = steps * training.episodes;
  const std::uint64_t step_bytes = cloning_step_bytes(*learner);
  if (step_bytes > 0 && recorded > limits::cloning_dataset_bytes / step_bytes) {
    spec.size_where.fail(fmt::format(
        "start: cloned records episodes x the steps of training.scenarios: {} episode(s) x "
        "{} step(s) x {} bytes a step is {:.3g} GB of teacher data, more than the limit of {} "
        "bytes (limits::cloning_dataset_bytes); lower episodes or the training scenarios' steps",
        training.episodes, steps, step_bytes,
        static_cast<double>(recorded) * static_cast<double>(step_bytes) / 1e9,
        limits::cloning_dataset_bytes));
  }
}

ClonedPolicy clone_teacher(const Experiment& experiment, const std::string& student,
                           const TrainingSpec& training) {
  const CloningSpec& cloning = *training.cloning;
  // The recording and the fit's copy are released as soon as they are not needed: the peak is
  // while the fit copies the recording, and compare_with_teacher records the teacher again.
  auto rows = std::make_unique<TeacherRecorder::Rows>(
      record_teacher(experiment, student, nullptr, training));
  const PluginPtr<Controller> learner = experiment.create_controller(student);
  const NetworkGainPolicy& policy = *network_gain_policy(*learner);
  const ParameterSpace space = learner->parameter_space();
  auto fit =
      std::make_unique<BatchFit>(policy.network(), policy.gain_low(), policy.gain_high(), *rows);
  if (fit->parameter_count() != space.size()) {
    throw PluginFailure(fmt::format("{}: its network has {} parameters, its parameter space {}",
                                    learner.site().label(), fit->parameter_count(), space.size()));
  }

  std::vector<double> parameters(space.size());
  Random random(derive_seed(training.seed, {kCloningStream}));
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    parameters[i] = std::clamp(random.uniform(-cloning.initial_range, cloning.initial_range),
                               space.lower[i], space.upper[i]);
  }
  // Adam with its usual constants, each step projected back into the parameter box.
  constexpr double kBeta1 = 0.9;
  constexpr double kBeta2 = 0.999;
  constexpr double kEpsilon = 1e-8;
  std::vector<double> gradient(parameters.size());
  std::vector<double> first(parameters.size(), 0.0);
  std::vector<double> second(parameters.size(), 0.0);
  ClonedPolicy cloned;
  cloned.report.teacher = cloning.teacher;
  cloned.report.samples = rows->steps;
  rows.reset();  // the fit holds its own copy
  cloned.report.iterations = cloning.iterations;
  double power1 = 1.0;
  double power2 = 1.0;
  for (std::size_t iteration = 0; iteration < cloning.iterations; ++iteration) {
    const double loss = fit->loss(parameters, gradient);
    if (iteration == 0)
      cloned.report.initial_loss = loss;
    power1 *= kBeta1;
    power2 *= kBeta2;
    for (std::size_t i = 0; i < parameters.size(); ++i) {
      first[i] = kBeta1 * first[i] + (1.0 - kBeta1) * gradient[i];
      second[i] = kBeta2 * second[i] + (1.0 - kBeta2) * gradient[i] * gradient[i];
      const double step = cloning.learning_rate * (first[i] / (1.0 - power1)) /
                          (std::sqrt(second[i] / (1.0 - power2)) + kEpsilon);
      parameters[i] = std::clamp(parameters[i] - step, space.lower[i], space.upper[i]);
    }
  }
  cloned.report.final_loss = fit->loss(parameters, gradient);
  if (cloning.iterations == 0)
    cloned.report.initial_loss = cloned.report.final_loss;
  fit.reset();
  cloned.report.gains = compare_with_teacher(experiment, student, parameters, training);
  cloned.parameters = std::move(parameters);
  return cloned;
}

std::vector<GainFitError> compare_with_teacher(const Experiment& experiment,
                                               const std::string& student,
                                               const std::vector<double>& parameters,
                                               const TrainingSpec& training) {
  const TeacherRecorder::Rows rows = record_teacher(experiment, student, &parameters, training);
  const PluginPtr<Controller> learner = experiment.create_controller(student);
  const NetworkGainPolicy& policy = *network_gain_policy(*learner);
  return fit_errors(policy.gain_names(), policy.gain_low(), policy.gain_high(), rows);
}

}  // namespace gs
