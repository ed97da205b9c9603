#include "gainsched/engine/experiment/experiment.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/engine/analysis/steady_state.hpp"
#include "gainsched/engine/experiment/identifier.hpp"
#include "gainsched/engine/experiment/presets.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/own_solver_plant.hpp"
#include "gainsched/plant_derivatives.hpp"
#include "sdk/plant_variable_names.hpp"

namespace gs {

namespace {

using detail::index_in;
using detail::names_of;
using detail::read_named_values;

void require_non_negative(const ConfigNode& node, double value) {
  if (value < 0.0)
    node.fail(fmt::format("expected a non-negative number, found {}", value));
}

/// A plugin name as written, or, when it is a path (has a '/' or ends in .so), that path
/// relative to the file it is written in.
std::string plugin_reference(const ConfigNode& plugin) {
  const std::string written = plugin.as_string();
  const bool is_path = written.find('/') != std::string::npos ||
                       (written.size() > 3 && written.substr(written.size() - 3) == ".so");
  return is_path ? plugin.resolve_path(written).string() : written;
}

/// Finding or checking a plugin failed because of what the file says: report it there.
template <class Create>
auto create_plugin(const ConfigNode& plugin_key, Create&& create) {
  try {
    return create();
  } catch (const PluginFailure&) {
    throw;  // the plugin's own code failed: not a problem of the file
  } catch (const PluginError& e) {
    plugin_key.fail(e.what());
  }
}

ConfigNode empty_settings(const ConfigNode& owner) {
  return ConfigNode::parse("{}", owner.location());
}

}  // namespace

Experiment::Experiment(ConfigNode document)
    : document_(std::move(document)), loader_(std::make_unique<PluginLoader>()) {}

Experiment::~Experiment() {
  // Controllers and the plant are plugin objects: release them before the loader's bookkeeping.
  prototypes_.clear();
  plant_ = PluginPtr<Plant>();
}

std::unique_ptr<Experiment> Experiment::load(const std::filesystem::path& file) {
  std::unique_ptr<Experiment> experiment(new Experiment(ConfigNode::load_file(file)));
  experiment->build();
  return experiment;
}

std::unique_ptr<Experiment> Experiment::parse(const std::string& yaml_text,
                                              const std::string& source_name) {
  std::unique_ptr<Experiment> experiment(new Experiment(ConfigNode::parse(yaml_text, source_name)));
  experiment->build();
  return experiment;
}

void Experiment::build() {
  if (document_.is_null())
    document_.fail("the experiment file is empty");
  if (!document_.is_map())
    document_.fail_expected("a mapping of experiment sections");
  const std::vector<std::string> sections{
      "name",       "description", "preset",    "plugin_paths", "plant",
      "integrator", "loop",        "scenarios", "controllers",  "controller_defaults",
      "simulate",   "run",         "analysis",  "include"};
  document_.allow_only(sections);
  if (auto preset = document_.find("preset")) {
    preset_ = preset->as_string();
    const ConfigNode defaults = load_preset(preset_, *preset);
    defaults.allow_only(sections);
    if (defaults.has("preset"))
      defaults["preset"].fail("a preset cannot name another preset");
    document_ = document_.layered_over(defaults);
  }
  if (auto name = document_.find("name")) {
    name_ = name->as_identifier("the experiment name");
  } else {
    name_ = document_.file().stem().string();
    document_.check_identifier(name_, "the experiment name (from the file name; set `name:`)");
  }
  if (auto paths = document_.find("plugin_paths")) {
    for (std::size_t i = 0; i < paths->size(); ++i) {
      const ConfigNode entry = paths->at(i);
      const std::filesystem::path directory = entry.resolve_path(entry.as_string());
      if (!std::filesystem::is_directory(directory)) {
        entry.fail(fmt::format("plugin folder '{}' does not exist", directory.string()));
      }
      loader_->add_directory(directory);
    }
  }
  parse_plant();
  integrator_ = document_.has("integrator") ? parse_integrator_settings(document_["integrator"])
                                            : IntegratorSettings{};
  parse_loop();
  check_initial_steady_state();
  parse_scenarios();
  parse_controllers();
  for (const auto& spec : controllers_)
    check_training(spec);
  parse_simulate();
  // Checked now so that `validate` refuses what `analyze` would; parsing integrates nothing.
  if (auto analysis = document_.find("analysis"))
    parse_analysis(*analysis, *this);
  if (auto run = document_.find("run"))
    parse_study_plan(*run, *this);
}

void Experiment::parse_plant() {
  const ConfigNode node = document_["plant"];
  node.allow_only({"plugin", "parameters", "initial_state", "settings"});
  const ConfigNode plugin = node["plugin"];
  const std::string plugin_ref = plugin_reference(plugin);
  const ConfigNode settings = node.find("settings").value_or(empty_settings(node));
  plant_ =
      create_plugin(plugin, [&] { return loader_->create_plant(plugin_ref, PlantArgs{settings}); });

  check_plant_names(plugin);
  loop_.parameters = plant_->default_parameters();
  if (auto parameters = node.find("parameters")) {
    read_named_values(*parameters, names_of(plant_->parameters()), "parameter", loop_.parameters);
  }
  initial_state_ = plant_->default_initial_state();
  if (auto initial = node.find("initial_state")) {
    if (initial->is_sequence()) {
      if (initial->size() != plant_->state_count()) {
        initial->fail(fmt::format("expected {} values (one per state: {}), found {}",
                                  plant_->state_count(),
                                  fmt::join(names_of(plant_->states()), ", "), initial->size()));
      }
      initial_state_ = initial->as_doubles();
    } else {
      read_named_values(*initial, names_of(plant_->states()), "state", initial_state_);
    }
    check_state_ranges(*initial, initial_state_);
  }
  loop_.initial_state = initial_state_;
}

void Experiment::check_plant_names(const ConfigNode& plugin) const {
  const auto refuse = [&](const std::string& what, const std::string& name,
                          const std::string& problem) {
    plugin.fail(fmt::format("plant plugin '{}' declares {} '{}', which {}", plant_.plugin_name(),
                            what, name, problem));
  };
  // The columns that gainsched's CSV files (trajectories, steady states, bands) add themselves.
  static const std::array<std::string_view, 9> built_in{
      "sub_episode", "step", "time", "cost", "seed", "converged", "residual", "t_start", "t_end"};
  const auto check = [&](const std::string& what, const std::vector<std::string>& names) {
    for (const auto& name : names) {
      if (const std::string problem = identifier_problem(name); !problem.empty())
        refuse(what, name, problem);
      if (std::find(built_in.begin(), built_in.end(), name) != built_in.end()) {
        refuse(what, name,
               fmt::format("is the name of a column gainsched writes itself ({})",
                           fmt::join(built_in, ", ")));
      }
    }
  };
  check("a state", names_of(plant_->states()));
  check("an input", names_of(plant_->inputs()));
  check("a disturbance", names_of(plant_->disturbances()));
  check("a parameter", names_of(plant_->parameters()));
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

void Experiment::check_state_ranges(const ConfigNode& where,
                                    const std::vector<double>& state) const {
  for (std::size_t i = 0; i < state.size(); ++i) {
    const StateInfo& info = plant_->states()[i];
    if (!std::isfinite(state[i]) || state[i] < info.lower || state[i] > info.upper) {
      where.fail(
          fmt::format("the initial value of state '{}' is {}, outside its range [{}, {}] "
                      "declared by plant '{}'",
                      info.name, state[i], info.lower, info.upper, plant_.plugin_name()));
    }
  }
}

void Experiment::check_initial_steady_state() {
  const Plant& plant = *plant_;
  const auto disturbances = plant.nominal_disturbances();
  std::vector<double> rates(plant.state_count(), 0.0);
  const PlantInputs held{loop_.initial_inputs, disturbances, loop_.parameters};
  // A plant that throws here fails in the first step of a run too, where the engine reports it
  // with the scenario and step (rates stay 0: no warning takes that report's place).
  const std::string nonfinite = nonfinite_rate(plant, initial_state_, held, rates);
  const ConfigNode where = document_["plant"].find("initial_state").value_or(document_["plant"]);
  if (!nonfinite.empty()) {
    where.fail(
        fmt::format("{} at the initial state under the initial inputs: check "
                    "plant.parameters and plant.initial_state",
                    nonfinite));
  }
  std::size_t worst = 0;
  double worst_relative = 0.0;
  for (std::size_t i = 0; i < rates.size(); ++i) {
    // Relative to the state's own size, so that units do not matter; a state at 0 counts in
    // its own unit.
    const double scale = initial_state_[i] != 0.0 ? std::abs(initial_state_[i]) : 1.0;
    const double relative = std::abs(rates[i]) / scale;
    if (relative > worst_relative) {
      worst_relative = relative;
      worst = i;
    }
  }
  // Drifting by more than a millionth of the state per control step is not a steady state.
  constexpr double steady_tolerance = 1e-6;
  if (worst_relative * loop_.dt > steady_tolerance) {
    warnings_.push_back(fmt::format(
        "{}: the initial state is not a steady state under the initial inputs: state '{}' moves "
        "at |dx/dt| = {:.3g} ({:.3g} of its value per unit of time, {:.3g} per step of dt = {})",
        where.location(), plant.states()[worst].name, std::abs(rates[worst]), worst_relative,
        worst_relative * loop_.dt, loop_.dt));
  }
}

void Experiment::parse_loop() {
  const ConfigNode node = document_["loop"];
  node.allow_only({"dt", "controlled", "cost", "noise", "warmup", "initial_inputs", "setpoint_lag",
                   "check_state_ranges", "input_delay"});
  loop_.check_state_ranges = node.get_bool("check_state_ranges", true);
  const Plant& plant = *plant_;
  const auto state_names = names_of(plant.states());
  const auto input_names = names_of(plant.inputs());

  const ConfigNode dt = node["dt"];
  loop_.dt = dt.as_double();
  if (loop_.dt <= 0.0)
    dt.fail(fmt::format("expected a positive time step, found {}", loop_.dt));
  if (loop_.dt < limits::min_time_step) {
    dt.fail(fmt::format("a time step of {} is below the limit of {} (limits::min_time_step)",
                        loop_.dt, limits::min_time_step));
  }

  const ConfigNode controlled = node["controlled"];
  if (controlled.size() == 0)
    controlled.fail("expected at least one controlled state");
  for (std::size_t i = 0; i < controlled.size(); ++i) {
    const ConfigNode entry = controlled.at(i);
    const std::string name = entry.as_string();
    if (std::find(loop_.controlled_names.begin(), loop_.controlled_names.end(), name) !=
        loop_.controlled_names.end()) {
      entry.fail(fmt::format("'{}' is listed twice", name));
    }
    loop_.controlled_states.push_back(index_in(state_names, name, entry, "state"));
    loop_.controlled_names.push_back(name);
  }

  loop_.cost.setpoint_error.assign(loop_.controlled_names.size(), 1.0);
  loop_.cost.input_change.assign(plant.input_count(), 0.0);
  if (auto cost = node.find("cost")) {
    cost->allow_only({"setpoint_error", "input_change"});
    if (auto weights = cost->find("setpoint_error")) {
      weights->allow_only(loop_.controlled_names);
      for (std::size_t j = 0; j < loop_.controlled_names.size(); ++j) {
        if (auto w = weights->find(loop_.controlled_names[j])) {
          loop_.cost.setpoint_error[j] = w->as_double();
          require_non_negative(*w, loop_.cost.setpoint_error[j]);
        }
      }
    }
    if (auto weights = cost->find("input_change")) {
      read_named_values(*weights, input_names, "input", loop_.cost.input_change);
      for (const auto& key : weights->keys()) {
        require_non_negative((*weights)[key], (*weights)[key].as_double());
      }
    }
  }

  loop_.noise.scale.assign(plant.state_count(), 0.0);
  if (auto noise = node.find("noise")) {
    noise->allow_only({"distribution", "scale", "enters_state"});
    const std::string distribution =
        noise->has("distribution")
            ? (*noise)["distribution"].as_choice({"none", "uniform", "gaussian"})
            : "uniform";
    loop_.noise.distribution = distribution == "none"      ? NoiseDistribution::none
                               : distribution == "uniform" ? NoiseDistribution::uniform
                                                           : NoiseDistribution::gaussian;
    if (auto scale = noise->find("scale")) {
      read_named_values(*scale, state_names, "state", loop_.noise.scale);
      for (const auto& key : scale->keys())
        require_non_negative((*scale)[key], (*scale)[key].as_double());
    }
    loop_.noise.enters_state = noise->get_bool("enters_state", false);
  }

  if (auto warmup = node.find("warmup")) {
    warmup->allow_only({"steps", "inputs", "repeat_history"});
    loop_.warmup_steps = warmup->get_size("steps", 0);
    if (loop_.warmup_steps > limits::history_steps) {
      (*warmup)["steps"].fail(
          fmt::format("a warm-up of {} steps is more than the limit of {} (limits::history_steps)",
                      loop_.warmup_steps, limits::history_steps));
    }
    loop_.warmup_repeats_history = warmup->get_bool("repeat_history", false);
    if (loop_.warmup_steps > 0) {
      const ConfigNode inputs = (*warmup)["inputs"];
      loop_.warmup_inputs.assign(plant.input_count(), std::nan(""));
      read_named_values(inputs, input_names, "input", loop_.warmup_inputs);
      for (std::size_t i = 0; i < plant.input_count(); ++i) {
        if (std::isnan(loop_.warmup_inputs[i])) {
          inputs.fail(fmt::format("missing the warm-up value of input '{}' (every input needs one)",
                                  input_names[i]));
        }
      }
    }
  }
  loop_.initial_inputs = loop_.warmup_steps > 0 ? loop_.warmup_inputs : plant.nominal_inputs();
  if (auto initial = node.find("initial_inputs")) {
    read_named_values(*initial, input_names, "input", loop_.initial_inputs);
  }
  const auto check_bounds = [&](const std::vector<double>& values, const ConfigNode& where,
                                const char* what) {
    for (std::size_t i = 0; i < values.size(); ++i) {
      const auto& info = plant.inputs()[i];
      if (values[i] < info.lower || values[i] > info.upper) {
        where.fail(fmt::format("{} of input '{}' is {}, outside its bounds [{}, {}]", what,
                               info.name, values[i], info.lower, info.upper));
      }
    }
  };
  if (loop_.warmup_steps > 0)
    check_bounds(loop_.warmup_inputs, node["warmup"], "the warm-up value");
  check_bounds(loop_.initial_inputs, node.find("initial_inputs").value_or(node),
               "the initial value");
  if (auto lag = node.find("setpoint_lag")) {
    const auto read_lag = [](const ConfigNode& entry) {
      const std::size_t steps = entry.as_size();
      if (steps > limits::history_steps) {
        entry.fail(
            fmt::format("a lag of {} steps is more than the limit of {} "
                        "(limits::history_steps)",
                        steps, limits::history_steps));
      }
      return steps;
    };
    if (lag->is_sequence()) {
      if (lag->size() > limits::history_steps)
        lag->fail(fmt::format("more than {} lags (limits::history_steps)", limits::history_steps));
      for (std::size_t i = 0; i < lag->size(); ++i)
        loop_.setpoint_lags.push_back(read_lag(lag->at(i)));
      if (loop_.setpoint_lags.empty())
        lag->fail("expected at least one lag");
    } else {
      // Older ages continue one step further each (LoopSettings::shown_setpoint_lag).
      loop_.setpoint_lags.push_back(read_lag(*lag));
    }
  }

  if (auto delay = node.find("input_delay"); delay && !delay->is_null()) {
    if (!delay->is_map())
      delay->fail_expected("a mapping from input names to delays in steps");
    // A dead time is a ring buffer of that many steps per loop: refuse sizes that are typos.
    constexpr std::size_t max_steps = 100000;
    loop_.input_delay.assign(plant.input_count(), 0);
    for (const auto& [key, entry] : delay->entries()) {
      const std::size_t steps = entry.as_size();
      if (steps > max_steps) {
        entry.fail(fmt::format("expected a delay of at most {} steps, found {}", max_steps, steps));
      }
      loop_.input_delay[index_in(input_names, key, entry, "input")] = steps;
    }
  }

  control_loop_.dt = loop_.dt;
  control_loop_.controlled_names = loop_.controlled_names;
  control_loop_.controlled_states = loop_.controlled_states;
}

SubEpisode Experiment::parse_sub_episode(const ConfigNode& node) const {
  const Plant& plant = *plant_;
  SubEpisode sub;
  const ConfigNode steps = node["steps"];
  sub.steps = steps.as_size();
  if (sub.steps == 0)
    steps.fail("expected a positive number of steps, found 0");
  if (sub.steps > limits::episode_steps) {
    steps.fail(
        fmt::format("{} steps is more than the limit of {} per scenario "
                    "(limits::episode_steps)",
                    sub.steps, limits::episode_steps));
  }

  sub.initial_state = initial_state_;
  if (auto initial = node.find("initial_state")) {
    read_named_values(*initial, names_of(plant.states()), "state", sub.initial_state);
    check_state_ranges(*initial, sub.initial_state);
  }

  const ConfigNode setpoints = node["setpoints"];
  if (!setpoints.is_map())
    setpoints.fail_expected("a mapping from controlled states to schedules");
  setpoints.allow_only(loop_.controlled_names);
  for (const auto& name : loop_.controlled_names) {
    auto schedule = setpoints.find(name);
    if (!schedule)
      setpoints.fail(fmt::format("missing the setpoint of controlled state '{}'", name));
    sub.setpoints.push_back(parse_schedule(*schedule, sub.steps));
  }

  const auto disturbance_names = names_of(plant.disturbances());
  for (const auto& d : plant.disturbances())
    sub.disturbances.emplace_back(d.nominal);
  if (auto disturbances = node.find("disturbances")) {
    if (!disturbances->is_map()) {
      disturbances->fail_expected("a mapping from disturbance names to schedules");
    }
    for (const auto& [key, entry] : disturbances->entries()) {
      sub.disturbances[index_in(disturbance_names, key, entry, "disturbance")] =
          parse_schedule(entry, sub.steps);
    }
  }
  return sub;
}

Scenario Experiment::parse_scenario(const std::string& name, const ConfigNode& node) const {
  node.allow_only(
      {"description", "steps", "initial_state", "setpoints", "disturbances", "sub_episodes"});
  Scenario scenario;
  scenario.name = name;
  if (auto subs = node.find("sub_episodes")) {
    if (subs->size() == 0)
      subs->fail("expected at least one sub-episode");
    std::size_t total_steps = 0;
    for (std::size_t i = 0; i < subs->size(); ++i) {
      const ConfigNode entry = subs->at(i);
      entry.allow_only({"steps", "initial_state", "setpoints", "disturbances"});
      scenario.sub_episodes.push_back(parse_sub_episode(entry.layered_over(node)));
      total_steps += scenario.sub_episodes.back().steps;
      if (total_steps > limits::episode_steps) {
        entry.fail(
            fmt::format("the sub-episodes of scenario '{}' add up to more than the limit "
                        "of {} steps (limits::episode_steps)",
                        name, limits::episode_steps));
      }
    }
  } else {
    scenario.sub_episodes.push_back(parse_sub_episode(node));
  }
  return scenario;
}

void Experiment::parse_scenarios() {
  const ConfigNode node = document_["scenarios"];
  if (!node.is_map())
    node.fail_expected("a mapping of named scenarios");
  const auto entries = node.entries();
  if (entries.empty())
    node.fail_expected("a mapping of named scenarios");
  if (entries.size() > limits::scenarios) {
    node.fail(fmt::format("{} scenarios is more than the limit of {} (limits::scenarios)",
                          entries.size(), limits::scenarios));
  }
  scenarios_.reserve(entries.size());
  for (const auto& [name, scenario] : entries) {
    scenario.check_identifier(name, "the scenario name");
    scenario_index_.emplace(name, scenarios_.size());
    scenarios_.push_back(parse_scenario(name, scenario));
  }
}

void Experiment::parse_controllers() {
  const ConfigNode node = document_["controllers"];
  if (!node.is_map())
    node.fail_expected("a mapping of named controllers");
  const auto entries = node.entries();
  if (entries.empty())
    node.fail_expected("a mapping of named controllers");
  const auto defaults = document_.find("controller_defaults");
  if (defaults && !defaults->is_map())
    defaults->fail_expected("a mapping from plugin names to settings");
  for (const auto& [name, section] : entries) {
    section.check_identifier(name, "the controller name");
    section.allow_only({"plugin", "description", "settings", "training"});
    const auto own_settings = section.find("settings");
    ControllerSpec spec{name, section["plugin"].as_string(), section,
                        own_settings.value_or(empty_settings(section)), std::nullopt};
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
    controllers_.push_back(std::move(spec));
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

void Experiment::parse_simulate() {
  simulate_.controller = controllers_.front().name;
  simulate_.scenario = scenarios_.front().name;
  if (auto node = document_.find("simulate")) {
    node->allow_only({"controller", "scenario", "noise", "seed"});
    if (auto c = node->find("controller")) {
      simulate_.controller = c->as_string();
      try {
        controller_spec(simulate_.controller);
      } catch (const ConfigError& e) {
        c->fail(e.what());
      }
    }
    if (auto s = node->find("scenario")) {
      simulate_.scenario = s->as_string();
      try {
        scenario(simulate_.scenario);
      } catch (const ConfigError& e) {
        s->fail(e.what());
      }
    }
    simulate_.noise = node->get_bool("noise", true);
    if (auto seed = node->find("seed"))
      simulate_.seed = seed->as_uint64();
  }
}

const Scenario& Experiment::scenario(const std::string& name) const {
  if (auto found = scenario_index_.find(name); found != scenario_index_.end())
    return scenarios_[found->second];
  std::vector<std::string> names;
  for (const auto& s : scenarios_)
    names.push_back(s.name);
  const std::string nearest = nearest_name(name, names);
  throw ConfigError(fmt::format("no scenario named '{}'{} (scenarios: {})", name,
                                nearest.empty() ? "" : fmt::format("; did you mean '{}'?", nearest),
                                fmt::join(names, ", ")));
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
