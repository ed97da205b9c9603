#pragma once
// What the `nmpc` controller takes from an estimate (Observation::estimate(), the controller's
// `estimator:`, docs/mpc.md#offset-free-nmpc): the initial state of the plan is the estimate's
// states; an augmented variable named as a plant disturbance replaces it over the whole horizon
// (and in the steady-state target), one named as a parameter replaces it in the model, and an
// output bias "<state>_bias" on a controlled state b makes the plan track r - b, so the
// measured y = x + b settles at r. That is what makes the NMPC offset-free: at a steady state of
// the estimator its model's prediction of the measurement equals the measurement.
//
// The names are resolved once, at the first estimate (the estimator's names do not change); the
// per-step read() then copies values only, without allocating.

#include <algorithm>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/error.hpp"
#include "gainsched/observation.hpp"
#include "gainsched/plant.hpp"

namespace gs::plugins {

class EstimatedModel {
 public:
  EstimatedModel(const Plant& plant, std::span<const std::size_t> controlled_states,
                 std::span<const double> disturbances, std::span<const double> parameters)
      : plant_(plant),
        controlled_(controlled_states.begin(), controlled_states.end()),
        disturbances_(disturbances.begin(), disturbances.end()),
        parameters_(parameters.begin(), parameters.end()),
        bias_(controlled_states.size(), 0.0) {}

  /// Takes this step's estimate; the first call resolves its names (gs::Error for a name the
  /// plant does not have, or an estimate without the plant's states).
  void read(const Observation& observation) {
    const auto values = observation.estimate();
    if (!resolved_)
      resolve(observation.estimate_names());
    if (values.size() != uses_.size() + plant_.state_count()) {
      throw Error(fmt::format("nmpc: the estimate has {} values, its names {}", values.size(),
                              uses_.size() + plant_.state_count()));
    }
    state_ = values.first(plant_.state_count());
    for (std::size_t i = 0; i < uses_.size(); ++i) {
      const double v = values[plant_.state_count() + i];
      switch (uses_[i].kind) {
        case Kind::disturbance:
          disturbances_[uses_[i].index] = v;
          break;
        case Kind::parameter:
          parameters_[uses_[i].index] = v;
          break;
        case Kind::bias:
          bias_[uses_[i].index] = v;
          break;
        case Kind::unused:
          break;
      }
    }
  }

  bool resolved() const { return resolved_; }
  std::span<const double> state() const { return state_; }
  std::span<const double> disturbances() const { return disturbances_; }
  std::span<const double> parameters() const { return parameters_; }

  /// Rows of setpoints (one per controlled variable each) become r - b.
  void bias_setpoints(std::span<double> rows) const {
    if (!any_bias_)
      return;
    const std::size_t width = bias_.size();
    for (std::size_t j = 0; j + width <= rows.size(); j += width) {
      for (std::size_t k = 0; k < width; ++k)
        rows[j + k] -= bias_[k];
    }
  }

  /// Which model variables come from the estimate, for the statistics.
  const std::string& description() const { return description_; }

 private:
  enum class Kind { disturbance, parameter, bias, unused };
  struct Use {
    Kind kind = Kind::unused;
    std::size_t index = 0;  ///< disturbance, parameter or controlled-variable index
  };

  void resolve(std::span<const std::string> names) {
    const std::size_t n = plant_.state_count();
    if (names.size() < n) {
      throw Error(fmt::format("nmpc: an estimate of {} variables has not the plant's {} states",
                              names.size(), n));
    }
    std::vector<std::string> parts{"state"};
    for (std::size_t i = n; i < names.size(); ++i) {
      const std::string& name = names[i];
      Use use;
      const auto named = [&](const auto& infos) {
        return static_cast<std::size_t>(
            std::find_if(infos.begin(), infos.end(),
                         [&](const auto& info) { return info.name == name; }) -
            infos.begin());
      };
      if (const std::size_t d = named(plant_.disturbances()); d < plant_.disturbance_count()) {
        use = {Kind::disturbance, d};
        parts.push_back(name + " (disturbance)");
      } else if (const std::size_t p = named(plant_.parameters()); p < plant_.parameter_count()) {
        use = {Kind::parameter, p};
        parts.push_back(name + " (parameter)");
      } else if (const std::size_t k = biased_controlled(name); k < controlled_.size()) {
        use = {Kind::bias, k};
        any_bias_ = true;
        parts.push_back(name + " (output bias)");
      } else if (!is_bias_of_a_state(name)) {
        throw Error(fmt::format(
            "nmpc: the estimate's '{}' is neither a disturbance, a parameter nor an output "
            "bias of the plant",
            name));
      }
      // A bias of a measured state that is not controlled only serves the estimation.
      uses_.push_back(use);
    }
    description_ = fmt::format("{}", fmt::join(parts, ", "));
    resolved_ = true;
  }

  static constexpr std::string_view kBias = "_bias";

  // The controlled-variable index of "<state>_bias", controlled_.size() if none.
  std::size_t biased_controlled(std::string_view name) const {
    if (!is_bias_of_a_state(name))
      return controlled_.size();
    const std::size_t x = plant_.state_index(name.substr(0, name.size() - kBias.size()));
    return static_cast<std::size_t>(std::find(controlled_.begin(), controlled_.end(), x) -
                                    controlled_.begin());
  }
  bool is_bias_of_a_state(std::string_view name) const {
    if (name.size() <= kBias.size() || !name.ends_with(kBias))
      return false;
    const std::string_view state = name.substr(0, name.size() - kBias.size());
    return std::any_of(plant_.states().begin(), plant_.states().end(),
                       [&](const StateInfo& info) { return info.name == state; });
  }

  const Plant& plant_;
  std::vector<std::size_t> controlled_;
  std::vector<double> disturbances_, parameters_, bias_;
  std::vector<Use> uses_;
  std::span<const double> state_;
  std::string description_;
  bool resolved_ = false;
  bool any_bias_ = false;
};

}  // namespace gs::plugins
