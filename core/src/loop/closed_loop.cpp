#include "gainsched/engine/loop/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "gainsched/error.hpp"
#include "gainsched/own_solver_plant.hpp"

namespace gs {

namespace {

// The plant call a step is inside, for the crash report: a plant with its own solver (a
// Co-Simulation FMU) is stepped by its integrator, never asked for derivatives.
const char* plant_step_call(const Plant& plant) {
  const auto* own = dynamic_cast<const OwnSolverPlant*>(&plant);
  return own != nullptr && own->has_own_solver()
             ? "its own solver's step (own_integrator()->advance(), a Co-Simulation FMU's "
               "fmi2DoStep)"
             : "derivatives() or jacobian()";
}

std::size_t max_delay(const LoopSettings& loop, const Plant& plant) {
  if (loop.input_delay.empty())
    return 0;
  if (loop.input_delay.size() != plant.input_count()) {
    throw ConfigError(fmt::format("loop.input_delay has {} values for the plant's {} inputs",
                                  loop.input_delay.size(), plant.input_count()));
  }
  return *std::max_element(loop.input_delay.begin(), loop.input_delay.end());
}

// The History buffers are sized from what the controller asks for: a plugin asking for 1e12
// steps is refused here rather than by an allocation failure.
std::size_t checked_history_depth(const PluginPtr<Controller>& controller) {
  const std::size_t depth = controller->history_depth();
  if (depth > ClosedLoop::kMaxHistoryDepth) {
    throw PluginFailure(fmt::format(
        "{}: history_depth() is {}, more than the {} steps the closed loop keeps at most",
        controller.site().label(), depth, ClosedLoop::kMaxHistoryDepth));
  }
  return std::max<std::size_t>(1, depth);
}

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr std::size_t kNoSignal = static_cast<std::size_t>(-1);

// The states some sub-episode of `scenario` measures through a declared `measurements:`.
std::vector<std::size_t> measured_states(const Scenario& scenario, std::size_t state_count) {
  std::vector<std::size_t> states;
  for (std::size_t x = 0; x < state_count; ++x) {
    const bool measured = std::any_of(
        scenario.sub_episodes.begin(), scenario.sub_episodes.end(), [&](const SubEpisode& sub) {
          return sub.measurements.declared && sub.measurements.measures(x);
        });
    if (measured)
      states.push_back(x);
  }
  return states;
}

bool same_variables(const std::vector<Constraint>& a, const std::vector<Constraint>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                    [](const Constraint& x, const Constraint& y) {
                      return x.kind == y.kind && x.index == y.index && x.name == y.name;
                    });
}

}  // namespace

ClosedLoop::ClosedLoop(const Plant& plant, const LoopSettings& loop,
                       const IntegratorSettings& integrator, PluginPtr<Controller> controller)
    : plant_(plant),
      loop_(loop),
      integrator_(make_integrator(plant, integrator)),
      controller_(std::move(controller)),
      plant_site_(plugin_site_of(plant)),
      plant_step_call_(plant_step_call(plant)),
      random_(0),
      state_(plant.state_count()),
      measurement_(plant.state_count()),
      previous_measurement_(plant.state_count()),
      setpoint_(loop.controlled_states.size()),
      inputs_(plant.input_count()),
      previous_inputs_(plant.input_count()),
      disturbances_(plant.disturbance_count()),
      measurements_(checked_history_depth(controller_), plant.state_count()),
      shown_setpoints_(measurements_.depth(), loop.controlled_states.size()),
      max_input_delay_(max_delay(loop, plant)),
      past_inputs_(std::max<std::size_t>(1, max_input_delay_), plant.input_count()),
      delayed_inputs_(plant.input_count()),
      requested_inputs_(plant.input_count()),
      rate_limits_(plant.input_count(), kInfinity) {}

std::vector<std::string> ClosedLoop::trajectory_columns() const {
  return closed_loop_columns(plant_, loop_.controlled_names, controller_->signal_names());
}

void ClosedLoop::set_estimator(PluginPtr<Estimator> estimator,
                               const MeasurementModel& measurements) {
  estimator_ = std::move(estimator);
  estimated_from_.clear();
  truth_kinds_.clear();
  truth_indices_.clear();
  if (!estimator_)
    return;
  for (const std::size_t x : measurements.states) {
    if (x >= plant_.state_count()) {
      throw ConfigError(
          fmt::format("the estimator's measurement model measures state {}, the "
                      "plant has {} states",
                      x, plant_.state_count()));
    }
  }
  estimated_from_ = measurements.states;
  estimator_input_.assign(estimated_from_.size(), 0.0);
  raw_measurement_.assign(plant_.state_count(), 0.0);
  const auto& names = estimator_->variable_names();
  if (names.size() < plant_.state_count()) {
    throw PluginFailure(
        fmt::format("{}: variable_names() names {} variables, fewer than the "
                    "plant's {} states it must begin with",
                    estimator_.site().label(), names.size(), plant_.state_count()));
  }
  const auto index_of = [](const auto& infos, const std::string& name) {
    const auto it = std::find_if(infos.begin(), infos.end(),
                                 [&](const auto& info) { return info.name == name; });
    return static_cast<std::size_t>(it - infos.begin());
  };
  for (std::size_t v = 0; v < names.size(); ++v) {
    Truth kind = Truth::none;
    std::size_t index = v;
    if (v < plant_.state_count()) {
      kind = Truth::state;
    } else if (index = index_of(plant_.disturbances(), names[v]);
               index < plant_.disturbance_count()) {
      kind = Truth::disturbance;
    } else if (index = index_of(plant_.parameters(), names[v]); index < loop_.parameters.size()) {
      kind = Truth::parameter;
    }
    truth_kinds_.push_back(kind);
    truth_indices_.push_back(index);
  }
  estimation_errors_.clear(names.size());
}

std::vector<std::string> ClosedLoop::trajectory_columns(const Scenario& scenario) const {
  std::vector<std::string> columns = trajectory_columns();
  for (const Constraint& c : scenario.constraints) {
    if (c.limits_level())
      columns.push_back("margin_" + c.name);
    if (c.limits_rate())
      columns.push_back("rate_margin_" + c.name);
  }
  for (const std::size_t x : measured_states(scenario, plant_.state_count()))
    columns.push_back(plant_.states()[x].name + "_meas");
  if (estimator_) {
    for (const std::string& name : estimator_->variable_names())
      columns.push_back(name + "_hat");
  }
  return columns;
}

void ClosedLoop::prepare_constraints(const Scenario& scenario) {
  if (monitored_ == &scenario && same_variables(monitor_.constraints(), scenario.constraints)) {
    monitor_.reset();
    return;
  }
  monitor_ = ConstraintMonitor(scenario.constraints);
  monitored_ = &scenario;
  const std::size_t count = scenario.constraints.size();
  constraint_values_.assign(count, 0.0);
  constraint_moves_.assign(count, 0.0);
  constraint_signals_.assign(count, kNoSignal);
  reads_signals_ = false;
  const auto signals = count > 0 ? controller_->signal_names() : std::vector<std::string>{};
  for (std::size_t i = 0; i < count; ++i) {
    const Constraint& c = scenario.constraints[i];
    if (c.kind == ConstrainedKind::output) {
      const auto it = std::find(signals.begin(), signals.end(), c.name);
      if (it != signals.end()) {
        constraint_signals_[i] = static_cast<std::size_t>(it - signals.begin());
        reads_signals_ = true;
      }
    } else if (c.index >=
               (c.kind == ConstrainedKind::state ? plant_.state_count() : plant_.input_count())) {
      throw ConfigError(fmt::format("the constraint on {} has index {}, beyond the plant's {}s",
                                    c.describe(), c.index, to_string(c.kind)));
    }
  }
}

void ClosedLoop::prepare_measured_columns(const Scenario& scenario) {
  if (measured_for_ == &scenario)
    return;
  measured_columns_ = measured_states(scenario, plant_.state_count());
  measured_for_ = &scenario;
}

void ClosedLoop::observe_constraints() {
  const std::vector<Constraint>& constraints = monitor_.constraints();
  const std::span<const double> signals =
      reads_signals_ ? controller_->signals() : std::span<const double>{};
  for (std::size_t i = 0; i < constraints.size(); ++i) {
    const Constraint& c = constraints[i];
    switch (c.kind) {
      case ConstrainedKind::state:
        constraint_values_[i] = state_[c.index];
        break;
      case ConstrainedKind::input:
        constraint_values_[i] = inputs_[c.index];
        constraint_moves_[i] = (rate_limited_ ? requested_inputs_[c.index] : inputs_[c.index]) -
                               previous_inputs_[c.index];
        break;
      case ConstrainedKind::output: {
        const std::size_t s = constraint_signals_[i];
        constraint_values_[i] = s < signals.size() ? signals[s] : 0.0;
        break;
      }
    }
  }
  monitor_.observe(elapsed_before_sub_ + time_, loop_.dt, constraint_values_, constraint_moves_);
}

std::string ClosedLoop::describe(const EpisodePosition& position) {
  return fmt::format("scenario '{}', sub-episode {}, step {}", position.scenario,
                     position.sub_episode, position.step);
}

EpisodeResult ClosedLoop::run(const Scenario& scenario, std::uint64_t seed, bool with_noise,
                              Trajectory* record) {
  EpisodeResult result;
  result.sub_episode_costs.reserve(scenario.sub_episodes.size());
  for (std::size_t i = 0; i < scenario.sub_episodes.size(); ++i) {
    const double cost = run_sub_episode(scenario, i, seed, with_noise, record);
    result.sub_episode_costs.push_back(cost);
    result.total_cost += cost;
  }
  result.violations = monitor_.summaries();
  if (estimator_)
    result.estimation = estimation_errors_;
  if (!std::isfinite(result.total_cost)) {
    throw IntegrationError(
        fmt::format("scenario '{}': the episode's cost, a sum of finite sub-episode costs, is {}",
                    scenario.name, result.total_cost));
  }
  return result;
}

void ClosedLoop::check_state_ranges(double time) const {
  const auto& states = plant_.states();
  for (std::size_t i = 0; i < state_.size(); ++i) {
    if (state_[i] < states[i].lower || state_[i] > states[i].upper) {
      throw IntegrationError(fmt::format(
          "at t = {}: state {} = {} left its physical range [{}, {}] (loop.check_state_ranges)",
          time + loop_.dt, states[i].name, state_[i], states[i].lower, states[i].upper));
    }
  }
}

double ClosedLoop::total_cost(const Scenario& scenario, std::uint64_t seed, bool with_noise) {
  double total = 0.0;
  for (std::size_t i = 0; i < scenario.sub_episodes.size(); ++i) {
    total += run_sub_episode(scenario, i, seed, with_noise, nullptr);
  }
  if (!std::isfinite(total)) {
    throw IntegrationError(
        fmt::format("scenario '{}': the episode's cost, a sum of finite sub-episode costs, is {}",
                    scenario.name, total));
  }
  return total;
}

void ClosedLoop::add_noise(std::span<double> values) {
  const auto& scale = loop_.noise.scale;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (scale[i] == 0.0)
      continue;
    values[i] += loop_.noise.distribution == NoiseDistribution::uniform
                     ? random_.uniform(-scale[i], scale[i])
                     : scale[i] * random_.normal();
  }
}

double ClosedLoop::run_sub_episode(const Scenario& scenario, std::size_t index, std::uint64_t seed,
                                   bool with_noise, Trajectory* record) {
  begin_sub_episode(scenario, index, seed, with_noise, record);
  double total = 0.0;
  while (step_ < sub_->steps) {
    if (interruption_check_)
      interruption_check_();
    const Observation observation = observe();
    total += act(observation, record);
  }
  if (!std::isfinite(total)) {
    throw IntegrationError(fmt::format(
        "scenario '{}', sub-episode {}: the sub-episode's cost, a sum of finite step costs, is {}",
        scenario.name, index, total));
  }
  return total;
}

void ClosedLoop::begin_sub_episode(const Scenario& scenario, std::size_t index, std::uint64_t seed,
                                   bool with_noise, Trajectory* record) {
  scenario_ = &scenario;
  sub_ = &scenario.sub_episodes[index];
  sub_index_ = index;
  const bool noisy = with_noise && loop_.noise.active();
  noise_enters_state_ = noisy && loop_.noise.enters_state;
  noise_on_measurement_ = noisy && !loop_.noise.enters_state;
  random_.reseed(derive_seed(seed, {index}));

  std::copy(sub_->initial_state.begin(), sub_->initial_state.end(), state_.begin());
  std::copy(loop_.initial_inputs.begin(), loop_.initial_inputs.end(), previous_inputs_.begin());
  // Before step 0 the plant has been receiving u_-1 for as long as any delay reaches back.
  if (max_input_delay_ > 0)
    past_inputs_.fill(loop_.initial_inputs);
  signal_count_ = record ? controller_->signal_names().size() : 0;
  if (record)
    row_.assign(record->columns().size(), 0.0);

  if (index == 0 || monitored_ != &scenario)
    prepare_constraints(scenario);
  elapsed_before_sub_ = 0.0;
  for (std::size_t i = 0; i < index; ++i)
    elapsed_before_sub_ += static_cast<double>(scenario.sub_episodes[i].steps) * loop_.dt;
  {
    // The limits in force in this sub-episode; an output this controller does not have is not
    // measured (its constraint is for the controllers that have that signal).
    std::vector<Constraint> limits =
        sub_->constraints.empty() ? scenario.constraints : sub_->constraints;
    for (std::size_t i = 0; i < limits.size() && i < constraint_signals_.size(); ++i) {
      if (limits[i].kind == ConstrainedKind::output && constraint_signals_[i] == kNoSignal) {
        limits[i].min = std::nullopt;
        limits[i].max = std::nullopt;
      }
    }
    monitor_.use_limits(limits);
    std::fill(rate_limits_.begin(), rate_limits_.end(), kInfinity);
    rate_limited_ = false;
    for (const Constraint& c : limits) {
      if (c.kind == ConstrainedKind::input && c.max_rate) {
        rate_limits_[c.index] = std::min(rate_limits_[c.index], *c.max_rate);
        rate_limited_ = true;
      }
    }
    std::size_t margins = 0;
    for (const Constraint& c : scenario.constraints)
      margins += (c.limits_level() ? 1 : 0) + (c.limits_rate() ? 1 : 0);
    prepare_measured_columns(scenario);
    const std::size_t base = trajectory_columns().size() + margins;
    const std::size_t measured = measured_columns_.size();
    const std::size_t columns = record ? record->columns().size() : 0;
    const std::size_t hats = estimator_ ? estimator_->size() : 0;
    const bool with_estimate = hats > 0 && columns == base + measured + hats;
    record_margins_ =
        record != nullptr && margins > 0 &&
        (columns == base || (measured > 0 && columns == base + measured) || with_estimate);
    record_measured_ =
        record != nullptr && measured > 0 && (columns == base + measured || with_estimate);
    record_estimate_ = record != nullptr && with_estimate;
  }
  sensors_.begin(sub_->measurements.declared ? sub_->measurements : loop_.measurements, seed, index,
                 with_noise);
  position_ = EpisodePosition{scenario.name, index, 0};
  {
    const PluginCallScope scope(controller_.site(), "reset()", &position_);
    controller_->reset();
  }
  if (estimator_) {
    if (index == 0)
      estimation_errors_.clear(estimator_->size());
    const PluginCallScope scope(estimator_.site(), "reset()", &position_);
    try {
      estimator_->reset(state_, derive_seed(seed, {index, kEstimatorStream}));
    } catch (const std::exception& e) {
      throw PluginFailure(fmt::format("{} failed in reset() in {}: {}", estimator_.site().label(),
                                      describe(position_), e.what()));
    }
  }
  // The integrator may carry a step size from interval to interval; starting each sub-episode
  // afresh keeps its result independent of what this worker ran before (training's 1 = N
  // threads guarantee).
  integrator_->reset();
  time_ = 0.0;
  step_ = 0;
}

Observation ClosedLoop::observe() {
  const SubEpisode& sub = *sub_;
  const std::size_t step = step_;
  const std::size_t controlled = loop_.controlled_states.size();
  position_.step = step;
  for (std::size_t j = 0; j < controlled; ++j)
    setpoint_[j] = sub.setpoints[j].at(step);
  for (std::size_t j = 0; j < disturbances_.size(); ++j) {
    disturbances_[j] = sub.disturbances[j].at(step);
  }
  std::copy(state_.begin(), state_.end(), measurement_.begin());
  if (noise_on_measurement_)
    add_noise(measurement_);
  if (sensors_.active())
    sensors_.measure(step, measurement_);
  if (estimator_)
    estimate(step);
  if (step == 0) {
    measurements_.fill(measurement_);
  } else {
    if (step - 1 < loop_.warmup_steps && loop_.warmup_repeats_history) {
      const auto latest = measurements_.age(0);
      std::copy(latest.begin(), latest.end(), previous_measurement_.begin());
      measurements_.fill(previous_measurement_);
    }
    measurements_.push(measurement_);
  }
  for (std::size_t age = 0; age < shown_setpoints_.depth(); ++age) {
    const std::size_t lag = loop_.shown_setpoint_lag(age);
    const std::size_t shown_step = step >= lag ? step - lag : 0;
    auto shown = shown_setpoints_.entry(age);
    for (std::size_t j = 0; j < controlled; ++j)
      shown[j] = sub.setpoints[j].at(shown_step);
  }
  Observation observation(measurements_, shown_setpoints_, setpoint_, previous_inputs_, step, time_,
                          loop_.dt, &sub, sub_index_);
  if (estimator_)
    observation.set_estimate(estimator_->estimate(), estimator_->variable_names());
  return observation;
}

void ClosedLoop::estimate(std::size_t step) {
  Estimator& estimator = *estimator_;
  const char* call = "predict()";
  try {
    if (step > 0) {
      // The inputs the plant integrated over the last interval: under a dead time, the delayed
      // ones (still in delayed_inputs_ from that act()).
      const PluginCallScope scope(estimator_.site(), call, &position_);
      estimator.predict(interval_start_, max_input_delay_ > 0
                                             ? std::span<const double>(delayed_inputs_)
                                             : std::span<const double>(previous_inputs_));
    }
    for (std::size_t j = 0; j < estimated_from_.size(); ++j)
      estimator_input_[j] = measurement_[estimated_from_[j]];
    call = "update()";
    const PluginCallScope scope(estimator_.site(), call, &position_);
    estimator.update(estimator_input_);
  } catch (const std::exception& e) {
    throw PluginFailure(fmt::format("{} failed in {} in {}: {}", estimator_.site().label(), call,
                                    describe(position_), e.what()));
  }
  const std::span<const double> z = estimator.estimate();
  if (z.size() != truth_kinds_.size()) {
    throw PluginFailure(
        fmt::format("{}: estimate() returned {} values in {}, but "
                    "variable_names() names {}",
                    estimator_.site().label(), z.size(), describe(position_), truth_kinds_.size()));
  }
  for (std::size_t v = 0; v < z.size(); ++v) {
    const std::size_t i = truth_indices_[v];
    switch (truth_kinds_[v]) {
      case Truth::state:
        estimation_errors_.add(v, z[v] - state_[i]);
        break;
      case Truth::disturbance:
        estimation_errors_.add(v, z[v] - disturbances_[i]);
        break;
      case Truth::parameter:
        estimation_errors_.add(v, z[v] - loop_.parameters[i]);
        break;
      case Truth::none:
        break;
    }
  }
  // The controller is shown the estimated states; `_meas` keeps what the sensors gave.
  std::copy(measurement_.begin(), measurement_.end(), raw_measurement_.begin());
  std::copy(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(measurement_.size()),
            measurement_.begin());
}

double ClosedLoop::act(const Observation& observation, Trajectory* record) {
  const std::size_t step = step_;
  const std::size_t controlled = loop_.controlled_states.size();
  const std::size_t inputs = plant_.input_count();
  const auto& input_info = plant_.inputs();
  const bool delayed = max_input_delay_ > 0;
  const PlantInputs held{
      delayed ? std::span<const double>(delayed_inputs_) : std::span<const double>(inputs_),
      disturbances_, loop_.parameters};
  Controller& controller = *controller_;
  try {
    std::copy(previous_inputs_.begin(), previous_inputs_.end(), inputs_.begin());
    try {
      const PluginCallScope scope(controller_.site(), "compute()", &position_);
      controller.compute(observation, inputs_);
    } catch (const std::exception& e) {
      throw PluginFailure(fmt::format("{} failed in {}: {}", controller_.site().label(),
                                      describe(position_), e.what()));
    } catch (...) {
      throw PluginFailure(
          fmt::format("{} threw a non-standard exception (not derived from "
                      "std::exception) in {}",
                      controller_.site().label(), describe(position_)));
    }
    if (step < loop_.warmup_steps) {
      std::copy(loop_.warmup_inputs.begin(), loop_.warmup_inputs.end(), inputs_.begin());
    }
    // A cost that overflows is refused where it happens: an episode scored inf (or nan) would
    // print as a result, and training would rank candidates by it.
    double cost = 0.0;
    for (std::size_t i = 0; i < inputs; ++i) {
      inputs_[i] = std::clamp(inputs_[i], input_info[i].lower, input_info[i].upper);
      if (rate_limited_) {
        // The bounds clamp first: a request beyond a bound is clipped, not a violation.
        requested_inputs_[i] = inputs_[i];
        const double rate = rate_limits_[i];
        if (rate < kInfinity) {
          inputs_[i] =
              std::clamp(inputs_[i], previous_inputs_[i] - rate, previous_inputs_[i] + rate);
        }
      }
      const double change = inputs_[i] - previous_inputs_[i];
      const double term = loop_.cost.input_change[i] * change * change;
      if (!std::isfinite(term)) {
        throw IntegrationError(fmt::format(
            "the cost of input {}'s move from {} to {} is {} (weight {}, loop.cost): it is not "
            "a finite number",
            input_info[i].name, previous_inputs_[i], inputs_[i], term, loop_.cost.input_change[i]));
      }
      cost += term;
    }
    for (std::size_t j = 0; j < controlled; ++j) {
      const double error = setpoint_[j] - state_[loop_.controlled_states[j]];
      const double term = loop_.cost.setpoint_error[j] * error * error;
      if (!std::isfinite(term)) {
        throw IntegrationError(fmt::format(
            "the cost of {}'s setpoint error {} is {} (weight {}, loop.cost): it is not a finite "
            "number",
            plant_.states()[loop_.controlled_states[j]].name, error, term,
            loop_.cost.setpoint_error[j]));
      }
      cost += term;
    }
    if (!std::isfinite(cost))
      throw IntegrationError(fmt::format("the step's cost, a sum of finite terms, is {}", cost));
    if (!monitor_.constraints().empty())
      observe_constraints();

    if (delayed) {
      // past_inputs_ holds u_k-1 (age 0) back to u_k-max; u_k joins it after the read.
      for (std::size_t i = 0; i < inputs; ++i) {
        const std::size_t delay = loop_.input_delay[i];
        delayed_inputs_[i] = delay == 0 ? inputs_[i] : past_inputs_.age(delay - 1)[i];
      }
      past_inputs_.push(inputs_);
    }
    try {
      const PluginCallScope scope(*plant_site_, plant_step_call_, &position_);
      integrator_->advance(held, time_, loop_.dt, state_);
    } catch (const IntegrationError&) {
      throw;
    } catch (const std::exception& e) {
      // Integrators rethrow what the plant threw, after their C frames.
      throw PluginFailure(
          fmt::format("{} failed in {}: {}", plant_site_->label(), describe(position_), e.what()));
    } catch (...) {
      throw PluginFailure(
          fmt::format("{} threw a non-standard exception (not derived from "
                      "std::exception) in {}",
                      plant_site_->label(), describe(position_)));
    }
    if (loop_.check_state_ranges)
      check_state_ranges(time_);
    if (noise_enters_state_)
      add_noise(state_);

    if (record)
      record_row(cost, *record);
    std::copy(inputs_.begin(), inputs_.end(), previous_inputs_.begin());
    interval_start_ = time_;
    time_ += loop_.dt;
    ++step_;
    return cost;
  } catch (const IntegrationError& e) {
    throw IntegrationError(fmt::format("scenario '{}', sub-episode {}, step {}: {}",
                                       scenario_->name, sub_index_, step, e.what()));
  }
}

std::size_t ClosedLoop::step_margins(std::span<double> margins) const {
  // The margins of the row's own values: the state after the step, the input applied, the
  // move requested.
  const std::vector<Constraint>& constraints = monitor_.constraints();
  std::size_t c = 0;
  for (std::size_t i = 0; i < constraints.size(); ++i) {
    const Constraint& limit = constraints[i];
    const Constraint& column = monitored_->constraints[i];
    double value = constraint_values_[i];
    if (limit.kind == ConstrainedKind::state)
      value = state_[limit.index];
    if (column.limits_level())
      margins[c++] = limit.margin(value);
    if (column.limits_rate())
      margins[c++] = limit.rate_margin(constraint_moves_[i]);
  }
  return c;
}

void ClosedLoop::record_row(double cost, Trajectory& record) {
  const std::size_t signal_count = signal_count_;
  std::size_t c = 0;
  row_[c++] = static_cast<double>(sub_index_);
  row_[c++] = static_cast<double>(step_);
  row_[c++] = time_;
  for (double v : setpoint_)
    row_[c++] = v;
  for (double v : inputs_)
    row_[c++] = v;
  for (double v : state_)
    row_[c++] = v;
  for (double v : disturbances_)
    row_[c++] = v;
  const auto signals = controller_->signals();
  if (signals.size() != signal_count) {
    throw PluginFailure(
        fmt::format("{}: signals() returned {} values in {}, but signal_names() names {}",
                    controller_.site().label(), signals.size(), describe(position_), signal_count));
  }
  for (std::size_t s = 0; s < signal_count; ++s)
    row_[c++] = signals[s];
  row_[c++] = cost;
  if (record_margins_)
    c += step_margins(std::span<double>(row_).subspan(c));
  if (record_measured_) {
    const std::vector<double>& measured = estimator_ ? raw_measurement_ : measurement_;
    for (const std::size_t x : measured_columns_)
      row_[c++] = measured[x];
  }
  if (record_estimate_) {
    for (const double v : estimator_->estimate())
      row_[c++] = v;
  }
  record.append(row_);
}

}  // namespace gs
