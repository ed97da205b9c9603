#pragma once
// A controller maps an Observation to the plant's inputs at every step.
//
// Controllers may keep per-episode memory (a PID keeps its past errors), so each episode worker
// owns its own copy, made with clone(); reset() starts a new episode. What an optimizer tunes is
// the controller's parameter vector, a box given by parameter_space().

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/observation.hpp"

namespace gs {

class ConfigNode;
class Plant;
struct LoopSettings;
struct IntegratorSettings;

/// The closed loop a controller is plugged into.
struct ControlLoop {
  double dt = 0.0;
  /// Names and plant state indices of the controlled variables, in setpoint order.
  std::vector<std::string> controlled_names;
  std::vector<std::size_t> controlled_states;

  /// Index into the setpoint vector of the controlled variable `name`; ConfigError naming `where`
  /// when `name` is not controlled.
  std::size_t controlled_index(const std::string& name, const ConfigNode& where) const;
};

/// What a controller plugin's constructor receives.
struct ControllerArgs {
  const ConfigNode& settings;  ///< the controller's `settings:` section (may be empty)
  const Plant& plant;
  const ControlLoop& loop;
  /// What a model-based controller (nmpc) plans with: the loop's cost weights, initial inputs and
  /// parameter values, and the experiment's integrator. Null outside an experiment (unit tests
  /// that build a controller by hand); a controller that needs them refuses to be made then.
  const LoopSettings* loop_settings = nullptr;
  const IntegratorSettings* integrator = nullptr;
};

/// A box of named, tunable parameters.
struct ParameterSpace {
  std::vector<std::string> names;
  std::vector<double> lower;
  std::vector<double> upper;
  std::size_t size() const { return names.size(); }
};

class Controller {
 public:
  virtual ~Controller();

  virtual std::unique_ptr<Controller> clone() const = 0;

  /// How many past measurements the controller reads (Observation::measurement(age < depth)).
  virtual std::size_t history_depth() const;
  /// The plant states the controller reads from Observation::measurement(); an experiment
  /// refuses to load when one of them is not measured (`measurements:`, docs/estimation.md),
  /// and a state it does not read may be NaN there. The default, std::nullopt, means every
  /// state (what a model-based controller planning from the whole state reads).
  virtual std::optional<std::vector<std::size_t>> observed_states() const;
  /// Forgets everything about the previous episode.
  virtual void reset() = 0;
  /// Writes the inputs for this step into `inputs`, which holds the previous inputs on entry.
  /// Must not allocate. The loop clamps the result to the plant's input bounds afterwards.
  virtual void compute(const Observation& observation, std::span<double> inputs) = 0;

  /// Names of extra per-step signals worth recording (for a PID layer: the gains it used).
  virtual std::vector<std::string> signal_names() const;
  /// Their values after the last compute(), one per signal name.
  virtual std::span<const double> signals() const;

  virtual ParameterSpace parameter_space() const = 0;
  virtual std::vector<double> parameters() const = 0;
  /// Sets the tunable parameters; `values` has parameter_space().size() entries.
  virtual void set_parameters(std::span<const double> values) = 0;

  /// The parameters as JSON. The default writes {"parameters": {name: value, ...}}.
  virtual nlohmann::json save() const;
  /// Reads what save() wrote; ConfigError when names or sizes do not match.
  virtual void load(const nlohmann::json& saved);

  /// What the controller has to report about every step it computed since it was made or
  /// cloned (a clone starts from nothing): counts and samples
  /// (gainsched/engine/loop/controller_statistics.hpp) that simulate, evaluate and run merge into
  /// their summaries; the default is an empty object.
  virtual nlohmann::json statistics() const;

 protected:
  Controller() = default;
  Controller(const Controller&) = default;
  Controller& operator=(const Controller&) = default;
};

}  // namespace gs
