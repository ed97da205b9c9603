#pragma once
// The feature vector a policy network reads, built from an Observation:
//   [measured variables at k, k-1, ..., k-h+1,  shown setpoints at k, ..., k-h+1]
// each normalised as (value - low)/(high - low), not clipped. Written in YAML as
//   observation:
//     history: 3
//     measurements: {Cb: [0, 1], T: [350, 390], V: [90, 102]}   # name: [low, high]
//     setpoints: {Cb: [0, 1], V: [99, 101]}
// (the reference's 15-value observation).

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "gainsched/controller.hpp"
#include "gainsched/observation.hpp"

namespace gs {

class ConfigNode;
class Plant;

class ObservationFeatures {
 public:
  ObservationFeatures() = default;
  /// Reads the mapping above; names are checked against the plant's states and the loop's
  /// controlled variables.
  ObservationFeatures(const ConfigNode& node, const Plant& plant, const ControlLoop& loop);

  std::size_t size() const { return history_ * (measured_.size() + setpoints_.size()); }
  std::size_t history_depth() const { return history_; }
  /// Feature names such as "Cb[k-1]" or "Cb_sp[k]".
  std::vector<std::string> names() const;
  /// The plant states the features read, each once, in the order of the mapping.
  std::vector<std::size_t> observed_states() const;
  /// Writes size() features; never allocates.
  void compute(const Observation& observation, std::span<double> features) const;

 private:
  struct Feature {
    std::string name;
    std::size_t index = 0;  // state index (measurements) or setpoint index (setpoints)
    double low = 0.0;
    double high = 1.0;
  };
  std::size_t history_ = 1;
  std::vector<Feature> measured_;
  std::vector<Feature> setpoints_;
};

}  // namespace gs
