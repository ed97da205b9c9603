#include "gainsched/engine/loop/episode_stepper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"
#include "gainsched/pid_settings.hpp"

namespace gs {

ActionMode parse_action_mode(const std::string& text) {
  if (text == "inputs")
    return ActionMode::inputs;
  if (text == "pid_gains")
    return ActionMode::pid_gains;
  throw ConfigError(
      fmt::format("action mode '{}': expected 'inputs' (the plant's inputs) or 'pid_gains' "
                  "(PID gains through a PID layer)",
                  text));
}

AgentInterface::AgentInterface(const Experiment& experiment, ActionMode mode,
                               const std::string& like)
    : mode_(mode) {
  const Plant& plant = experiment.plant();
  const ControlLoop& loop = experiment.control_loop();
  const ControllerSpec* spec = like.empty() ? nullptr : &experiment.controller_spec(like);
  if (spec) {
    if (auto observation = spec->settings.find("observation")) {
      features_.emplace(*observation, plant, loop);
      observation_names_ = features_->names();
    }
  }
  if (features_) {
    observed_states_ = features_->observed_states();
  } else {
    const Measurements& measured = experiment.loop().measurements;
    for (std::size_t x = 0; x < plant.state_count(); ++x) {
      if (measured.measures(x)) {
        observation_names_.push_back(plant.states()[x].name);
        measured_states_.push_back(x);
      }
    }
    observed_states_ = measured_states_;
    for (const auto& name : loop.controlled_names)
      observation_names_.push_back(name + "_sp");
  }
  if (mode == ActionMode::inputs) {
    for (const auto& u : plant.inputs()) {
      action_names_.push_back(u.name);
      action_lower_.push_back(u.lower);
      action_upper_.push_back(u.upper);
    }
    return;
  }
  if (!spec) {
    throw ConfigError(
        "actions as PID gains need a controller whose `loops:` give the gains' bounds (a cirl "
        "controller of the experiment, as `like`)");
  }
  auto bounds = input_bounds(plant);
  input_lower_ = std::move(bounds.lower);
  input_upper_ = std::move(bounds.upper);
  const ControllerArgs args{spec->settings, plant, loop};
  pid_options_ = read_pid_options(spec->settings);
  const auto loops = read_pid_loops(spec->settings["loops"], args, pid_options_,
                                    PidBoundsRule::required, {"kp", "tau_i", "tau_d"});
  for (const auto& pid : loops) {
    pid_loops_.push_back(pid.loop);
    if (std::find(observed_states_.begin(), observed_states_.end(), pid.loop.state_index) ==
        observed_states_.end()) {
      observed_states_.push_back(pid.loop.state_index);
    }
    for (std::size_t g = 0; g < kPidGainNames.size(); ++g) {
      action_names_.push_back(fmt::format("{}_{}", kPidGainNames[g], pid.measured));
      // The gains' bounds, which the actions in [-1, 1] are mapped onto.
      action_lower_.push_back(pid.bounds[g][0]);
      action_upper_.push_back(pid.bounds[g][1]);
    }
  }
}

std::size_t AgentInterface::history_depth() const {
  return features_ ? features_->history_depth() : 1;
}

void AgentInterface::observe(const Observation& observation, std::span<double> values) const {
  if (features_) {
    features_->compute(observation, values);
    return;
  }
  const auto measured = observation.measurement(0);
  const auto setpoint = observation.setpoint();
  const std::size_t shown = measured_states_.size();
  for (std::size_t i = 0; i < shown; ++i)
    values[i] = measured[measured_states_[i]];
  std::copy(setpoint.begin(), setpoint.end(), values.begin() + static_cast<std::ptrdiff_t>(shown));
}

void AgentInterface::check_action(std::span<const double> action) const {
  if (action.size() != action_size()) {
    throw std::invalid_argument(fmt::format("an action has {} values ({}), not {}", action_size(),
                                            fmt::join(action_names_, ", "), action.size()));
  }
  for (std::size_t i = 0; i < action.size(); ++i) {
    if (!std::isfinite(action[i])) {
      throw std::invalid_argument(fmt::format("action {} ({}) is {}: expected a finite number", i,
                                              action_names_[i], action[i]));
    }
  }
}

AgentController::AgentController(std::shared_ptr<const AgentInterface> agent, Policy policy)
    : agent_(std::move(agent)), policy_(std::move(policy)) {
  if (agent_->mode() == ActionMode::pid_gains) {
    layer_ = PidLayer(agent_->pid_loops_, agent_->pid_options_, agent_->input_lower_,
                      agent_->input_upper_);
    gains_.resize(agent_->pid_loops_.size());
    signal_names_ = agent_->action_names();
    for (std::size_t i = 0; i < agent_->action_size(); ++i)
      signal_names_.push_back(fmt::format("a{}", i));
  }
  signals_.assign(signal_names_.size(), 0.0);
  observation_buffer_.assign(agent_->observation_size(), 0.0);
  action_buffer_.assign(agent_->action_size(), 0.0);
}

std::unique_ptr<Controller> AgentController::clone() const {
  return std::make_unique<AgentController>(*this);
}

void AgentController::reset() {
  layer_.reset();
}

void AgentController::compute(const Observation& observation, std::span<double> inputs) {
  std::span<const double> action = action_;
  if (policy_) {
    agent_->observe(observation, observation_buffer_);
    policy_(observation_buffer_, action_buffer_);
    agent_->check_action(action_buffer_);
    action = action_buffer_;
  }
  if (agent_->mode() == ActionMode::inputs) {
    std::copy(action.begin(), action.end(), inputs.begin());
    return;
  }
  // As the cirl controller: a clamped into [-1, 1], then mapped onto the gain's bounds.
  const std::size_t n = action.size();
  for (std::size_t i = 0; i < n; ++i) {
    signals_[n + i] = action[i];
    const double a = std::clamp(action[i], -1.0, 1.0);
    signals_[i] = from_unit_interval(a, agent_->action_lower_[i], agent_->action_upper_[i]);
  }
  for (std::size_t loop = 0; loop < gains_.size(); ++loop)
    gains_[loop] = PidGains{signals_[3 * loop], signals_[3 * loop + 1], signals_[3 * loop + 2]};
  layer_.compute(observation, gains_, inputs);
}

void AgentController::set_parameters(std::span<const double> values) {
  if (!values.empty())
    throw ConfigError("an agent's controller has no parameters of its own");
}

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

PluginPtr<Controller> agent_controller(std::shared_ptr<const AgentInterface> agent,
                                       AgentController*& created) {
  auto controller = std::make_unique<AgentController>(std::move(agent));
  created = controller.get();
  return PluginPtr<Controller>(nullptr, std::move(controller), "agent");
}

}  // namespace

EpisodeStepper::EpisodeStepper(const Experiment& experiment,
                               std::shared_ptr<const AgentInterface> agent,
                               const std::string& scenario, bool noise, bool record)
    : agent_(std::move(agent)),
      scenario_(experiment.scenario(scenario)),
      noise_(noise && experiment.has_noise()),
      record_(record),
      controller_(nullptr),
      loop_(experiment.plant(), experiment.loop(), experiment.integrator(),
            agent_controller(agent_, controller_)),
      observation_(agent_->observation_size(), 0.0) {
  // A scenario may take a sensor away that the agent reads: refuse it now, not with NaN later.
  const Plant& plant = experiment.plant();
  for (std::size_t i = 0; i < scenario_.sub_episodes.size(); ++i) {
    const Measurements& m = scenario_.sub_episodes[i].measurements;
    for (const std::size_t x : agent_->observed_states()) {
      if (!m.measures(x)) {
        throw ConfigError(
            fmt::format("scenario '{}', sub-episode {}: the agent reads state '{}', which this "
                        "sub-episode's measurements do not measure",
                        scenario_.name, i, plant.states()[x].name));
      }
    }
  }
  for (const Constraint& c : scenario_.constraints) {
    if (c.limits_level())
      margin_names_.push_back("margin_" + c.name);
    if (c.limits_rate())
      margin_names_.push_back("rate_margin_" + c.name);
  }
  margins_.assign(margin_names_.size(), kInfinity);
  margin_hard_.assign(margin_names_.size(), 0);
}

void EpisodeStepper::reset(std::uint64_t seed) {
  seed_ = seed;
  sub_episode_ = 0;
  steps_taken_ = 0;
  if (record_) {
    // simulate's columns: the margins and the sensors' `_meas` included.
    trajectory_ = Trajectory(loop_.trajectory_columns(scenario_));
    trajectory_.reserve_rows(scenario_.total_steps());
  }
  loop_.begin_sub_episode(scenario_, 0, seed_, noise_, record_ ? &trajectory_ : nullptr);
  std::fill(margins_.begin(), margins_.end(), kInfinity);
  std::fill(margin_hard_.begin(), margin_hard_.end(), 0);
  running_ = true;
  observe();
}

void EpisodeStepper::observe() {
  current_.emplace(loop_.observe());
  agent_->observe(*current_, observation_);
}

EpisodeStepper::StepResult EpisodeStepper::step(std::span<const double> action) {
  if (!running_) {
    throw std::logic_error(steps_taken_ == 0
                               ? "step() before reset(): an episode starts with reset()"
                               : "step() after the episode's end: reset() starts another");
  }
  agent_->check_action(action);
  controller_->set_action(action);
  StepResult result;
  result.cost = loop_.act(*current_, record_ ? &trajectory_ : nullptr);
  ++steps_taken_;
  if (!margins_.empty()) {
    // Before the next sub-episode puts its limits in force.
    loop_.step_margins(margins_);
    std::size_t column = 0;
    const std::vector<Constraint>& in_force = loop_.constraints_in_force();
    for (std::size_t i = 0; i < in_force.size(); ++i) {
      const char hard = in_force[i].hard ? 1 : 0;
      if (scenario_.constraints[i].limits_level())
        margin_hard_[column++] = hard;
      if (scenario_.constraints[i].limits_rate())
        margin_hard_[column++] = hard;
    }
  }
  if (loop_.step() == scenario_.sub_episodes[sub_episode_].steps) {
    if (sub_episode_ + 1 == scenario_.sub_episodes.size()) {
      // The loop observes the state the last action led to as it would before one more step;
      // only the noise stream of this, the last, sub-episode moves on, and reset() reseeds it.
      observe();
      running_ = false;
      result.terminated = true;
      return result;
    }
    ++sub_episode_;
    loop_.begin_sub_episode(scenario_, sub_episode_, seed_, noise_,
                            record_ ? &trajectory_ : nullptr);
  }
  observe();
  return result;
}

}  // namespace gs
