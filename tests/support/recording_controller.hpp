#pragma once
// Wraps a controller and records, at every step, the policy features it was shown and the
// setpoints in force: what the reference files list as obs0..14 and Cb_sp, V_sp.

#include <memory>
#include <vector>

#include "gainsched/controller.hpp"
#include "gainsched/observation_features.hpp"
#include "gainsched/plugin_loader.hpp"

namespace gs::testing {

class RecordingController final : public Controller {
 public:
  RecordingController(PluginPtr<Controller> inner, ObservationFeatures features)
      : inner_(std::move(inner)), features_(std::move(features)), scratch_(features_.size()) {}

  std::unique_ptr<Controller> clone() const override {
    throw std::logic_error("RecordingController is not meant to be cloned");
  }
  std::size_t history_depth() const override {
    return std::max(inner_->history_depth(), features_.history_depth());
  }
  void reset() override { inner_->reset(); }
  void compute(const Observation& observation, std::span<double> inputs) override {
    features_.compute(observation, scratch_);
    observations.push_back(scratch_);
    inner_->compute(observation, inputs);
  }
  std::vector<std::string> signal_names() const override { return inner_->signal_names(); }
  std::span<const double> signals() const override { return inner_->signals(); }
  ParameterSpace parameter_space() const override { return inner_->parameter_space(); }
  std::vector<double> parameters() const override { return inner_->parameters(); }
  void set_parameters(std::span<const double> values) override { inner_->set_parameters(values); }

  std::vector<std::vector<double>> observations;

 private:
  PluginPtr<Controller> inner_;
  ObservationFeatures features_;
  std::vector<double> scratch_;
};

}  // namespace gs::testing
