// The `controllers:` section (over `controller_defaults:`): each controller's plugin, settings
// and training, checked when the experiment loads, and the controllers made from them.

#include <unordered_map>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "experiment_sections.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/experiment/identifier.hpp"
#include "gainsched/engine/loop/sensor_model.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/engine/training/behaviour_cloning.hpp"

namespace gs {

using detail::create_plugin;
using detail::empty_settings;
using detail::plugin_reference;

void Experiment::parse_controllers() {
  const auto entries = detail::named_entries(document_["controllers"], "controllers");
  const auto defaults = document_.find("controller_defaults");
  if (defaults && !defaults->is_map())
    defaults->fail_expected("a mapping from plugin names to settings");
  estimator_measurements_ = sensor_model(*plant_, loop_, loop_.measurements);
  for (const auto& [name, section] : entries) {
    section.check_identifier(name, "the controller name");
    section.allow_only({"plugin", "description", "settings", "training", "estimator"});
    const auto own_settings = section.find("settings");
    ControllerSpec spec{name,         section["plugin"].as_string(),
                        section,      own_settings.value_or(empty_settings(section)),
                        std::nullopt, std::nullopt};
    if (defaults) {
      if (auto plugin_defaults = defaults->find(spec.plugin)) {
        // Without settings of its own, the controller's are the defaults, under their own key
        // path (controller_defaults.<plugin>...) rather than the empty path of a made-up node.
        spec.settings =
            own_settings ? own_settings->layered_over(*plugin_defaults) : *plugin_defaults;
      }
    }
    const std::string plugin_ref = plugin_reference(section["plugin"]);
    prototypes_.push_back(create_plugin(section["plugin"], [&] {
      return loader_->create_controller(
          plugin_ref, ControllerArgs{spec.settings, *plant_, control_loop_, &loop_, &integrator_});
    }));
    check_trajectory_columns(section, *prototypes_.back());
    spec.training = section.find("training");
    spec.estimator = section.find("estimator");
    estimator_prototypes_.push_back(parse_estimator(spec));
    controllers_.push_back(std::move(spec));
  }
}

void Experiment::check_trajectory_columns(const ConfigNode& section,
                                          const Controller& controller) const {
  const auto signals = controller.signal_names();
  for (const auto& signal : signals) {
    if (const std::string problem = identifier_problem(signal); !problem.empty()) {
      section["plugin"].fail(fmt::format("controller plugin '{}' names a signal '{}', which {}",
                                         section["plugin"].as_string(), signal, problem));
    }
  }
  // trajectory.csv names a column by its header: two columns of one name make it ambiguous.
  const auto columns = closed_loop_columns(*plant_, loop_.controlled_names, signals);
  std::unordered_map<std::string_view, std::size_t> first;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const auto [seen, inserted] = first.emplace(columns[i], i);
    if (!inserted) {
      section["plugin"].fail(fmt::format(
          "the trajectory columns of plant '{}' with controller plugin '{}' name column {} and "
          "column {} '{}' (columns: {}); a plant's variable cannot be called like a built-in "
          "column or another variable",
          plant_.plugin_name(), section["plugin"].as_string(), seen->second + 1, i + 1, columns[i],
          fmt::join(columns, ", ")));
    }
  }
}

void Experiment::check_training(const ControllerSpec& spec) const {
  if (!spec.training)
    return;
  std::vector<std::string> budgets{""};
  if (auto named = spec.training->find("budgets")) {
    for (const auto& [name, budget] : named->entries()) {
      budget.check_identifier(name, "the budget name");
      budgets.push_back(name);
    }
  }
  for (const auto& budget : budgets) {
    const TrainingSpec training = parse_training(*spec.training, budget, *this);
    // Every budget: a budget's episodes change the size of the teacher data.
    if (training.cloning)
      check_cloning(*this, spec.name, training);
    // Creating the optimizer checks its settings now rather than when training starts.
    const ConfigNode optimizer =
        budget.empty() ? (*spec.training)["optimizer"] : spec.training->at("optimizer");
    create_plugin(optimizer, [&] {
      return loader_->create_optimizer(plugin_reference(optimizer),
                                       OptimizerArgs{training.optimizer_settings});
    });
  }
}

TrainingSpec Experiment::training(const std::string& name, const std::string& budget) const {
  const ControllerSpec& spec = controller_spec(name);
  if (!spec.training) {
    spec.node.fail(fmt::format("controller '{}' has no training section", name));
  }
  TrainingSpec training = parse_training(*spec.training, budget, *this);
  training.optimizer = plugin_reference((*spec.training)["optimizer"]);
  return training;
}

const ControllerSpec& Experiment::controller_spec(const std::string& name) const {
  std::vector<std::string> names;
  for (const auto& c : controllers_) {
    if (c.name == name)
      return c;
    names.push_back(c.name);
  }
  const std::string nearest = nearest_name(name, names);
  throw ConfigError(fmt::format("no controller named '{}'{} (controllers: {})", name,
                                nearest.empty() ? "" : fmt::format("; did you mean '{}'?", nearest),
                                fmt::join(names, ", ")));
}

PluginPtr<Controller> Experiment::create_controller(const std::string& name) const {
  const ControllerSpec& spec = controller_spec(name);
  const auto index = static_cast<std::size_t>(&spec - controllers_.data());
  return clone_controller(prototypes_[index]);
}

}  // namespace gs
