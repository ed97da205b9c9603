#pragma once
// A controller that runs an estimator before another one and hands it the estimate, in the order
// the closed loop runs a controller entry's `estimator:` (gainsched/estimator.hpp: at step k,
// predict() over the previous interval with the inputs applied in it, not at the first step;
// update() with the measurement of step k; then the controller). The benchmarks use it to time
// the offset-free NMPC as one step: estimator and controller together.

#include <algorithm>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/controller.hpp"
#include "gainsched/estimator.hpp"
#include "gainsched/observation.hpp"

namespace gs::bench {

class EstimatedController final : public Controller {
 public:
  /// `measured`: the plant state of each measured value (the estimator's MeasurementModel);
  /// `x0`: the prior of every episode.
  EstimatedController(std::unique_ptr<Controller> inner, std::unique_ptr<Estimator> estimator,
                      std::vector<std::size_t> measured, std::vector<double> x0)
      : inner_(std::move(inner)),
        estimator_(std::move(estimator)),
        measured_(std::move(measured)),
        x0_(std::move(x0)),
        y_(measured_.size()) {}

  std::unique_ptr<Controller> clone() const override {
    return std::make_unique<EstimatedController>(inner_->clone(), estimator_->clone(), measured_,
                                                 x0_);
  }
  std::size_t history_depth() const override { return inner_->history_depth(); }
  void reset() override {
    inner_->reset();
    estimator_->reset(x0_, 0);
    started_ = false;
  }
  void compute(const Observation& observation, std::span<double> inputs) override {
    if (started_)
      estimator_->predict(observation.time() - observation.dt(), observation.previous_inputs());
    started_ = true;
    const auto x = observation.measurement();
    std::transform(measured_.begin(), measured_.end(), y_.begin(),
                   [&](std::size_t i) { return x[i]; });
    estimator_->update(y_);
    Observation estimated = observation;
    estimated.set_estimate(estimator_->estimate(), estimator_->variable_names());
    inner_->compute(estimated, inputs);
  }
  std::vector<std::string> signal_names() const override { return inner_->signal_names(); }
  std::span<const double> signals() const override { return inner_->signals(); }
  ParameterSpace parameter_space() const override { return {}; }
  std::vector<double> parameters() const override { return {}; }
  void set_parameters(std::span<const double>) override {}
  nlohmann::json statistics() const override { return inner_->statistics(); }
  const Estimator& estimator() const { return *estimator_; }

 private:
  std::unique_ptr<Controller> inner_;
  std::unique_ptr<Estimator> estimator_;
  std::vector<std::size_t> measured_;
  std::vector<double> x0_, y_;
  bool started_ = false;
};

}  // namespace gs::bench
