#pragma once
// An experiment file, loaded and checked: the plant, the loop, the scenarios and the controllers.
//
// Loading validates everything a run would use (every key, every plugin and its settings), so
// `gainsched validate` and a run refuse the same files with the same messages.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "gainsched/config.hpp"
#include "gainsched/controller.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/estimator.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/loop_settings.hpp"
#include "gainsched/plugin_loader.hpp"
#include "gainsched/scenario.hpp"

namespace gs {

struct ControllerSpec {
  std::string name;
  std::string plugin;
  ConfigNode node;      ///< the controller's section
  ConfigNode settings;  ///< its settings, over the experiment's controller_defaults for the plugin
  std::optional<ConfigNode> training;   ///< its `training:` section, if it has one
  std::optional<ConfigNode> estimator;  ///< its `estimator:` section, if it has one
};

/// The `simulate:` section: what `gainsched simulate` runs when the command line does not say.
struct SimulateDefaults {
  std::string controller;
  std::string scenario;
  bool noise = true;
  std::uint64_t seed = 0;
};

class Experiment {
 public:
  /// Loads and validates `file`; throws ConfigError (bad input) or PluginError.
  static std::unique_ptr<Experiment> load(const std::filesystem::path& file);
  /// The same from YAML text (`source_name` stands for the file in messages).
  static std::unique_ptr<Experiment> parse(const std::string& yaml_text,
                                           const std::string& source_name);
  ~Experiment();

  const std::string& name() const { return name_; }
  /// The document as loaded, layered over its preset.
  const ConfigNode& document() const { return document_; }
  const std::string& preset() const { return preset_; }

  const Plant& plant() const { return *plant_; }
  const std::string& plant_plugin() const { return plant_.plugin_name(); }
  const LoopSettings& loop() const { return loop_; }
  /// Whether a noisy run draws anything: the loop's `noise:` or a sensor's own noise (in the
  /// loop's `measurements:` or a scenario's). What a run with noise "on" reports as noisy.
  bool has_noise() const;
  const ControlLoop& control_loop() const { return control_loop_; }
  const IntegratorSettings& integrator() const { return integrator_; }

  const std::vector<Scenario>& scenarios() const { return scenarios_; }
  /// ConfigError listing the scenarios when there is none called `name`.
  const Scenario& scenario(const std::string& name) const;

  const std::vector<ControllerSpec>& controllers() const { return controllers_; }
  const ControllerSpec& controller_spec(const std::string& name) const;
  /// A fresh controller configured as the experiment says.
  PluginPtr<Controller> create_controller(const std::string& name) const;
  /// A fresh clone of controller `name`'s estimator (its `estimator:` section), built on
  /// estimator_measurements(); empty when it has none. What every ClosedLoop running the
  /// controller is given (ClosedLoop::set_estimator).
  PluginPtr<Estimator> create_estimator(const std::string& name) const;
  /// What the estimators are told is measured: the loop's sensors (sensor_model()).
  const MeasurementModel& estimator_measurements() const { return estimator_measurements_; }
  /// The training of controller `name` with budget `budget` ("" for the section as written);
  /// ConfigError when it has no training section or no such budget.
  TrainingSpec training(const std::string& name, const std::string& budget) const;

  const SimulateDefaults& simulate_defaults() const { return simulate_; }
  /// What loading found questionable but not wrong (an initial state that is not a steady
  /// state), each "file:line:col: message".
  const std::vector<std::string>& warnings() const { return warnings_; }
  PluginLoader& loader() const { return *loader_; }

 private:
  explicit Experiment(ConfigNode document);
  // experiment.cpp
  void build();
  void parse_simulate();
  // plant_section.cpp
  void parse_plant();
  void check_plant_names(const ConfigNode& plugin) const;
  void check_state_ranges(const ConfigNode& where, const std::vector<double>& state) const;
  void check_initial_steady_state();
  // loop_section.cpp (its subsections: loop_<subsection>.cpp)
  void parse_loop();
  // scenario_section.cpp
  void parse_scenarios();
  Scenario parse_scenario(const std::string& name, const ConfigNode& node) const;
  SubEpisode parse_sub_episode(const ConfigNode& node) const;
  void align_constraints(Scenario& scenario) const;
  void warn_outside_constraints(const ConfigNode& node, const Scenario& scenario);
  void check_constraint_outputs() const;
  /// Refuses a controller that reads a state some scenario does not measure (loop_measurements).
  void check_measured_observations() const;
  /// The node that declares the sensors of sub-episode `sub_episode` of scenario `scenario`: its
  /// own `measurements:`, its scenario's, else the loop's.
  ConfigNode measurements_node(std::size_t scenario, std::size_t sub_episode) const;
  // controller_section.cpp
  void parse_controllers();
  void check_training(const ControllerSpec& spec) const;
  void check_trajectory_columns(const ConfigNode& section, const Controller& controller) const;
  // controller_estimator.cpp
  PluginPtr<Estimator> parse_estimator(const ControllerSpec& spec) const;
  void check_estimator_measurements(const ControllerSpec& spec) const;

  ConfigNode document_;
  std::string name_;
  std::string preset_;
  std::unique_ptr<PluginLoader> loader_;
  PluginPtr<Plant> plant_;
  std::vector<double> initial_state_;
  IntegratorSettings integrator_;
  LoopSettings loop_;
  ControlLoop control_loop_;
  std::vector<Scenario> scenarios_;
  std::unordered_map<std::string, std::size_t> scenario_index_;
  std::vector<ControllerSpec> controllers_;
  std::vector<PluginPtr<Controller>> prototypes_;
  // One per controller, empty for a controller without an `estimator:`.
  std::vector<PluginPtr<Estimator>> estimator_prototypes_;
  MeasurementModel estimator_measurements_;
  SimulateDefaults simulate_;
  std::vector<std::string> warnings_;
};

}  // namespace gs
