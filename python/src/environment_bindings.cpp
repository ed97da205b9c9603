// The step-by-step episode (gs::EpisodeStepper) behind gainsched.Env and gainsched.VectorEnv:
// one environment, or a batch of them stepped in one call, with the GIL released while C++
// integrates.
//
// Threads: each object's calls are serialised by a mutex of its own, taken with the GIL released
// (so a thread waiting for it never blocks the others' Python), and nothing done under it needs
// the GIL (so the holder never waits for a thread that waits for the mutex): one Env stepped from
// several threads gives each call whole, in some order, never a corrupted stepper.
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "gainsched/engine/loop/episode_stepper.hpp"
#include "gainsched/engine/loop/parameter_sampling.hpp"
#include "gainsched/error.hpp"

namespace gs::python {

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

py::array_t<double> to_array(std::span<const double> values) {
  return py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
}

Array action_array(const py::object& action, std::size_t rows, std::size_t size) {
  Array array = Array::ensure(action);
  if (!array)
    throw py::value_error("an action must be an array of numbers");
  const bool single = rows == 0;
  const bool fits = single
                        ? (array.ndim() == 1 && static_cast<std::size_t>(array.shape(0)) == size)
                        : (array.ndim() == 2 && static_cast<std::size_t>(array.shape(0)) == rows &&
                           static_cast<std::size_t>(array.shape(1)) == size);
  if (!fits) {
    throw py::value_error(
        single
            ? fmt::format("an action has shape ({},), not {}", size, shape_of(array))
            : fmt::format("the actions have shape ({}, {}), not {}", rows, size, shape_of(array)));
  }
  return array;
}

/// `work()` (C++ only: no Python object may be touched) under `mutex`, taken with the GIL
/// released; what it returns is returned with the GIL held again.
template <typename Work>
auto serialised(std::mutex& mutex, Work&& work) -> decltype(work()) {
  py::gil_scoped_release release;
  const std::lock_guard<std::mutex> lock(mutex);
  return work();
}

std::vector<double> copy_of(std::span<const double> values) {
  return {values.begin(), values.end()};
}

/// `values`, row after row, as a (rows, columns) array.
py::array_t<double> matrix(std::size_t rows, std::size_t columns,
                           const std::vector<double>& values) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(columns)});
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

/// Whether the engine clips `action`: an input beyond its bounds, a gain's a beyond [-1, 1].
bool clipped(const AgentInterface& agent, std::span<const double> action) {
  const bool gains = agent.mode() == ActionMode::pid_gains;
  for (std::size_t i = 0; i < action.size(); ++i) {
    const double low = gains ? -1.0 : agent.action_lower()[i];
    const double high = gains ? 1.0 : agent.action_upper()[i];
    if (action[i] < low || action[i] > high)
      return true;
  }
  return false;
}

/// Per margin column of `stepper`: whether the limit in force at the last step was hard.
std::vector<char> hard_columns(const EpisodeStepper& stepper) {
  std::vector<char> hard(stepper.margin_names().size());
  for (std::size_t i = 0; i < hard.size(); ++i)
    hard[i] = stepper.margin_hard(i) ? 1 : 0;
  return hard;
}

py::array_t<bool> bool_array(const std::vector<char>& values, std::size_t rows = 0) {
  const std::size_t columns = rows == 0 ? values.size() : values.size() / rows;
  py::array_t<bool> out =
      rows == 0
          ? py::array_t<bool>(static_cast<py::ssize_t>(columns))
          : py::array_t<bool>({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(columns)});
  for (std::size_t i = 0; i < values.size(); ++i)
    out.mutable_data()[i] = values[i] != 0;
  return out;
}

/// The episode's violation metrics so far: per constraint, to_json(Constraint, summary) (the
/// limits declared for the scenario).
nlohmann::json violations_of(const EpisodeStepper& stepper) {
  nlohmann::json list = nlohmann::json::array();
  const auto& constraints = stepper.scenario().constraints;
  const auto& summaries = stepper.violations();
  for (std::size_t i = 0; i < constraints.size() && i < summaries.size(); ++i)
    list.push_back(to_json(constraints[i], summaries[i]));
  return list;
}

py::object to_python(const nlohmann::json& json) {
  return py::module_::import("json").attr("loads")(json.dump());
}

/// The parameters `stepper`'s scenario varies (drawn per episode or set to another value than
/// plant.parameters): its `param_<name>` trajectory columns, in plant order.
std::vector<std::size_t> varied_of(const Experiment& experiment, const EpisodeStepper& stepper) {
  return varied_parameters(stepper.scenario(), experiment.loop().parameters);
}

/// Their values in the sub-episode under way, the episode's draws included; under the mutex.
std::vector<double> varied_values(const EpisodeStepper& stepper,
                                  const std::vector<std::size_t>& varied) {
  std::vector<double> values;
  const auto parameters = stepper.plant_parameters();
  for (const std::size_t i : varied)
    values.push_back(i < parameters.size() ? parameters[i] : std::nan(""));
  return values;
}

/// One environment: the experiment it steps and its stepper.
class Stepper {
 public:
  Stepper(SharedExperiment experiment, const std::string& scenario, const std::string& action,
          const std::string& like, bool noise, bool record)
      : experiment_(std::move(experiment)),
        agent_(
            std::make_shared<const AgentInterface>(*experiment_, parse_action_mode(action), like)),
        stepper_(*experiment_, agent_,
                 scenario.empty() ? experiment_->simulate_defaults().scenario : scenario, noise,
                 record),
        varied_(varied_of(*experiment_, stepper_)) {}

  const AgentInterface& agent() const { return *agent_; }
  /// The parameters the scenario varies (varied_of()).
  const std::vector<std::size_t>& varied() const { return varied_; }
  /// Their names, in that order.
  std::vector<std::string> varied_names() const {
    std::vector<std::string> names;
    for (const std::size_t i : varied_)
      names.push_back(experiment_->plant().parameters()[i].name);
    return names;
  }
  const Experiment& experiment() const { return *experiment_; }
  EpisodeStepper& stepper() { return stepper_; }
  const EpisodeStepper& stepper() const { return stepper_; }
  /// What serialises this environment's calls (see the top of this file).
  std::mutex& mutex() const { return mutex_; }
  /// Whether the last step's action was clipped (set by step(), under mutex()).
  bool last_clipped = false;

 private:
  mutable std::mutex mutex_;
  SharedExperiment experiment_;
  std::shared_ptr<const AgentInterface> agent_;
  EpisodeStepper stepper_;
  std::vector<std::size_t> varied_;
};

/// B environments of one experiment and scenario, stepped together.
class VectorStepper {
 public:
  VectorStepper(const SharedExperiment& experiment, std::size_t count, const std::string& scenario,
                const std::string& action, const std::string& like, bool noise, bool record) {
    if (count == 0)
      throw py::value_error("a vector environment needs at least 1 environment");
    for (std::size_t i = 0; i < count; ++i)
      steppers_.push_back(
          std::make_unique<Stepper>(experiment, scenario, action, like, noise, record));
    clipped_.assign(count, 0);
  }
  /// Row by row: whether the last step's action was clipped.
  py::array_t<bool> clipped_rows() {
    const std::vector<char> rows_clipped = serialised(mutex_, [&] { return clipped_; });
    py::array_t<bool> rows(static_cast<py::ssize_t>(rows_clipped.size()));
    for (std::size_t i = 0; i < rows_clipped.size(); ++i)
      rows.mutable_data()[i] = rows_clipped[i] != 0;
    return rows;
  }
  std::size_t size() const { return steppers_.size(); }
  const Stepper& front() const { return *steppers_.front(); }
  const AgentInterface& agent() const { return steppers_.front()->agent(); }
  const Experiment& experiment() const { return steppers_.front()->experiment(); }

  py::array_t<double> reset(const std::vector<std::uint64_t>& seeds,
                            const std::optional<std::vector<bool>>& mask) {
    if (seeds.size() != steppers_.size()) {
      throw py::value_error(
          fmt::format("{} seeds for {} environments", seeds.size(), steppers_.size()));
    }
    const std::vector<char> selected = selection(mask);
    const std::vector<double> seen = serialised(mutex_, [&] {
      if (!mask)
        broken_.clear();
      for (std::size_t i = 0; i < steppers_.size(); ++i) {
        if (selected[i] != 0)
          steppers_[i]->stepper().reset(seeds[i]);
      }
      return observations();
    });
    return observation_array(seen);
  }

  /// The copies' last margins (count, columns) and whether each limit was hard.
  py::tuple margins() {
    const std::size_t count = steppers_.size();
    std::vector<double> values;
    std::vector<char> hard;
    serialised(mutex_, [&] {
      for (const auto& s : steppers_) {
        const auto m = s->stepper().margins();
        values.insert(values.end(), m.begin(), m.end());
        const auto h = hard_columns(s->stepper());
        hard.insert(hard.end(), h.begin(), h.end());
      }
    });
    return py::make_tuple(matrix(count, values.size() / count, values), bool_array(hard, count));
  }

  /// Per varied parameter, each copy's value (the copies' episodes draw their own plants).
  py::dict plant_parameters() {
    const std::size_t count = steppers_.size();
    const std::vector<std::size_t>& varied = front().varied();
    const std::vector<double> values = serialised(mutex_, [&] {
      std::vector<double> all;
      for (const auto& s : steppers_) {
        const std::vector<double> own = varied_values(s->stepper(), varied);
        all.insert(all.end(), own.begin(), own.end());
      }
      return all;
    });
    py::dict dict;
    const std::vector<std::string> names = front().varied_names();
    for (std::size_t p = 0; p < names.size(); ++p) {
      py::array_t<double> column(static_cast<py::ssize_t>(count));
      for (std::size_t i = 0; i < count; ++i)
        column.mutable_data()[i] = values[i * names.size() + p];
      dict[py::str(names[p])] = column;
    }
    return dict;
  }

  const EpisodeStepper& copy(std::size_t i) const {
    if (i >= steppers_.size())
      throw py::index_error(fmt::format("copy {} of {}", i, steppers_.size()));
    return steppers_[i]->stepper();
  }
  std::mutex& mutex() { return mutex_; }

  py::tuple step(const py::object& actions, const std::optional<std::vector<bool>>& mask) {
    const std::size_t count = steppers_.size();
    const std::vector<char> selected = selection(mask);
    const std::size_t width = agent().action_size();
    const Array array = action_array(actions, count, width);
    const double* data = array.data();
    // All or nothing: every row is checked before any environment steps, so that a refused
    // action leaves the copies where they were (in step with each other).
    for (std::size_t i = 0; i < count; ++i) {
      try {
        agent().check_action(std::span<const double>(data + i * width, width));
      } catch (const std::invalid_argument& e) {
        throw py::value_error(
            fmt::format("actions[{}] (environment {} of {}): {}; no environment "
                        "was stepped",
                        i, i, count, e.what()));
      }
    }
    std::vector<double> cost(count);
    std::vector<char> done(count);
    const std::vector<double> seen = serialised(mutex_, [&] {
      if (!broken_.empty())
        throw std::logic_error(broken_);
      for (std::size_t i = 0; i < count; ++i)
        clipped_[i] = clipped(agent(), std::span<const double>(data + i * width, width)) ? 1 : 0;
      for (std::size_t i = 0; i < count; ++i) {
        if (selected[i] == 0)
          continue;
        try {
          const auto result =
              steppers_[i]->stepper().step(std::span<const double>(data + i * width, width));
          cost[i] = result.cost;
          done[i] = result.terminated ? 1 : 0;
        } catch (const std::exception& e) {
          if (i > 0) {
            // The copies before it have stepped: they are out of step until reset().
            broken_ = fmt::format(
                "step(): environment {} failed in the last step after environments 0 to {} had "
                "taken it ({}): reset() starts the copies again",
                i, i - 1, e.what());
          }
          throw;
        }
      }
      return observations();
    });
    py::array_t<double> costs(static_cast<py::ssize_t>(count));
    py::array_t<bool> terminated(static_cast<py::ssize_t>(count));
    std::copy(cost.begin(), cost.end(), costs.mutable_data());
    for (std::size_t i = 0; i < count; ++i)
      terminated.mutable_data()[i] = done[i] != 0;
    return py::make_tuple(observation_array(seen), costs, terminated);
  }

 private:
  /// Every environment's observation, row by row (after the last step, the final state's);
  /// under mutex_.
  std::vector<double> observations() const {
    const std::size_t width = agent().observation_size();
    std::vector<double> out(steppers_.size() * width, 0.0);
    for (std::size_t i = 0; i < steppers_.size(); ++i) {
      const auto seen = steppers_[i]->stepper().observation();
      std::copy(seen.begin(), seen.end(), out.begin() + static_cast<std::ptrdiff_t>(i * width));
    }
    return out;
  }

  py::array_t<double> observation_array(const std::vector<double>& values) const {
    const std::size_t width = agent().observation_size();
    py::array_t<double> obs(
        {static_cast<py::ssize_t>(steppers_.size()), static_cast<py::ssize_t>(width)});
    std::copy(values.begin(), values.end(), obs.mutable_data());
    return obs;
  }

  /// Per copy: whether `mask` (none: every copy) selects it; ValueError for a wrong length.
  std::vector<char> selection(const std::optional<std::vector<bool>>& mask) const {
    if (!mask)
      return std::vector<char>(steppers_.size(), 1);
    if (mask->size() != steppers_.size()) {
      throw py::value_error(
          fmt::format("a mask of {} values for {} environments", mask->size(), steppers_.size()));
    }
    return {mask->begin(), mask->end()};
  }

  std::mutex mutex_;
  std::vector<std::unique_ptr<Stepper>> steppers_;
  std::vector<char> clipped_;
  /// Why step() is refused until reset(): a step that failed part-way through the copies.
  std::string broken_;
};

template <typename Class, typename Get>
void bind_agent_properties(Class& c, Get&& agent_of) {
  c.def_property_readonly(
       "observation_names",
       [agent_of](const typename Class::type& s) { return agent_of(s).observation_names(); },
       "The observation's entries, e.g. 'Cb[k-1]' (a feature) or 'Cb_sp' (a setpoint).")
      .def_property_readonly(
          "action_names",
          [agent_of](const typename Class::type& s) { return agent_of(s).action_names(); },
          "The action's entries: the inputs, or the gains ('kp_Cb', 'tau_i_Cb', ...).")
      .def_property_readonly(
          "action_mode",
          [agent_of](const typename Class::type& s) {
            return agent_of(s).mode() == ActionMode::inputs ? "inputs" : "pid_gains";
          },
          "'inputs' or 'pid_gains'.")
      .def_property_readonly(
          "action_lower",
          [agent_of](const typename Class::type& s) {
            return to_array(agent_of(s).action_lower());
          },
          "Lower bounds: of the inputs, or of the gains the a map onto.")
      .def_property_readonly(
          "action_upper",
          [agent_of](const typename Class::type& s) {
            return to_array(agent_of(s).action_upper());
          },
          "Upper bounds: of the inputs, or of the gains the a map onto.")
      // The loop's warm-up: steps k < warmup_steps of each sub-episode apply loop.warmup's
      // inputs, whatever the action (info["warmup"] in gainsched.Env).
      .def_property_readonly(
          "warmup_steps",
          [](const typename Class::type& s) { return s.experiment().loop().warmup_steps; },
          "Steps k < warmup_steps of each sub-episode apply the warm-up inputs.");
}

}  // namespace

void bind_environment(py::module_& m) {
  py::class_<Stepper> stepper(m, "_Stepper");
  stepper
      .def(py::init<SharedExperiment, const std::string&, const std::string&, const std::string&,
                    bool, bool>(),
           py::arg("experiment"), py::arg("scenario") = "", py::arg("action") = "inputs",
           py::arg("like") = "", py::arg("noise") = true, py::arg("record") = false,
           "The stepper behind gainsched.Env (use that): one scenario of `experiment`, stepped "
           "from Python. Raises ConfigError for an unknown scenario, action mode or controller.")
      .def(
          "reset",
          [](Stepper& s, std::uint64_t seed) {
            return to_array(serialised(s.mutex(), [&] {
              s.stepper().reset(seed);
              return copy_of(s.stepper().observation());
            }));
          },
          py::arg("seed"),
          "Starts the episode of simulate(seed=seed); returns its first observation (float64).")
      .def(
          "step",
          [](Stepper& s, const py::object& action) {
            const Array array = action_array(action, 0, s.agent().action_size());
            const std::span<const double> chosen(array.data(), s.agent().action_size());
            std::vector<double> observation;
            const EpisodeStepper::StepResult result = serialised(s.mutex(), [&] {
              const auto stepped = s.stepper().step(chosen);
              s.last_clipped = clipped(s.agent(), chosen);
              // After the last step: the final state's observation (EpisodeStepper).
              observation = copy_of(s.stepper().observation());
              return stepped;
            });
            return py::make_tuple(to_array(observation), result.cost, result.terminated);
          },
          py::arg("action"),
          "Applies `action` for one step; returns (observation, cost, terminated), the "
          "observation after the last step being the final state's. ValueError for an action "
          "of the wrong shape or not finite; RuntimeError before reset() or after the end.")
      .def_property_readonly(
          "clipped",
          [](const Stepper& s) { return serialised(s.mutex(), [&] { return s.last_clipped; }); },
          "Whether the last step's action was clipped: an input beyond its bounds, a gain's a "
          "beyond [-1, 1].")
      .def_property_readonly(
          "margin_names", [](const Stepper& s) { return s.stepper().margin_names(); },
          "The constraints' margin columns of simulate's trajectory ('margin_x', "
          "'rate_margin_u'), the order of margins.")
      .def_property_readonly(
          "margins",
          [](const Stepper& s) {
            std::vector<char> hard;
            const std::vector<double> values = serialised(s.mutex(), [&] {
              hard = hard_columns(s.stepper());
              return copy_of(s.stepper().margins());
            });
            return py::make_tuple(to_array(values), bool_array(hard));
          },
          "(margins, hard) of the last step: per margin column, its signed margin (the value "
          "of the step's trajectory row: negative outside the limit; +inf before the first "
          "step and where no such limit is in force) and whether that limit is hard.")
      .def_property_readonly(
          "violations",
          [](const Stepper& s) {
            return to_python(serialised(s.mutex(), [&] { return violations_of(s.stepper()); }));
          },
          "The episode's violation metrics so far: per constraint, a dict with 'variable', "
          "'kind', 'hard', its limits and 'level' / 'rate' (steps_violated, "
          "largest_violation, integrated_violation, first_violation_time), as summary.json.")
      .def_property_readonly(
          "sub_episode",
          [](const Stepper& s) {
            return serialised(s.mutex(), [&] { return s.stepper().sub_episode(); });
          },
          "The sub-episode under way (from 0).")
      .def_property_readonly(
          "steps_taken",
          [](const Stepper& s) {
            return serialised(s.mutex(), [&] { return s.stepper().steps_taken(); });
          },
          "The episode's steps so far.")
      .def_property_readonly(
          "total_steps", [](const Stepper& s) { return s.stepper().scenario().total_steps(); },
          "The steps of an episode (all sub-episodes).")
      .def_property_readonly(
          "scenario", [](const Stepper& s) { return s.stepper().scenario().name; },
          "The scenario's name.")
      .def_property_readonly(
          "noise", [](const Stepper& s) { return s.stepper().noise(); },
          "Whether the loop's noise is on.")
      .def_property_readonly(
          "state",
          [](const Stepper& s) {
            return to_array(serialised(s.mutex(), [&] { return copy_of(s.stepper().state()); }));
          },
          "The plant's state now (a copy).")
      .def_property_readonly(
          "varied_parameters", &Stepper::varied_names,
          "The parameters the scenario varies (drawn per episode, or another value than "
          "plant.parameters): its param_<name> trajectory columns, in plant order.")
      .def_property_readonly(
          "plant_parameters",
          [](const Stepper& s) {
            const std::vector<double> values =
                serialised(s.mutex(), [&] { return varied_values(s.stepper(), s.varied()); });
            py::dict dict;
            const std::vector<std::string> names = s.varied_names();
            for (std::size_t i = 0; i < names.size(); ++i)
              dict[py::str(names[i])] = values[i];
            return dict;
          },
          "{name: value} of each varied parameter in the simulated plant of the sub-episode "
          "under way: this episode's draws (made by reset() from its seed) and the scenario's "
          "own values; empty when the scenario varies none.")
      .def_property_readonly(
          "last_inputs",
          [](const Stepper& s) {
            return to_array(
                serialised(s.mutex(), [&] { return copy_of(s.stepper().last_inputs()); }));
          },
          "The inputs of the last step (a copy).")
      .def_property_readonly(
          "trajectory_columns",
          [](const Stepper& s) {
            return serialised(s.mutex(), [&] { return s.stepper().trajectory().columns(); });
          },
          "The recorded trajectory's column names (simulate's).")
      .def_property_readonly(
          "trajectory_values",
          [](const Stepper& s) {
            std::size_t rows = 0;
            std::size_t columns = 0;
            const std::vector<double> copied = serialised(s.mutex(), [&] {
              const Trajectory& t = s.stepper().trajectory();
              rows = t.rows();
              columns = t.columns().size();
              return copy_of(t.values());
            });
            return matrix(rows, columns, copied);
          },
          "The recorded trajectory so far, (rows, columns), with record=True.");
  bind_agent_properties(stepper,
                        [](const Stepper& s) -> const AgentInterface& { return s.agent(); });

  py::class_<VectorStepper> vector(m, "_VectorStepper");
  vector
      .def(py::init<const SharedExperiment&, std::size_t, const std::string&, const std::string&,
                    const std::string&, bool, bool>(),
           py::arg("experiment"), py::arg("count"), py::arg("scenario") = "",
           py::arg("action") = "inputs", py::arg("like") = "", py::arg("noise") = true,
           py::arg("record") = false,
           "The stepper behind gainsched.VectorEnv (use that): `count` copies of one scenario. "
           "ValueError for count 0; ConfigError as _Stepper.")
      .def("reset", &VectorStepper::reset, py::arg("seeds"), py::arg("mask") = py::none(),
           "Starts copy i's episode of simulate(seed=seeds[i]) (with `mask`: only the copies "
           "it selects); returns the (count, n) observations. ValueError unless there is one "
           "seed (and mask value) per copy.")
      .def("step", &VectorStepper::step, py::arg("actions"), py::arg("mask") = py::none(),
           "Applies row i of the (count, m) `actions` to copy i (with `mask`: only to the "
           "copies it selects, the others' cost 0); returns (observations, costs, terminated). "
           "All or nothing: ValueError naming a bad row before any copy steps; RuntimeError "
           "until reset() after a copy failed part-way through a step.")
      .def_property_readonly(
          "margin_names", [](const VectorStepper& s) { return s.copy(0).margin_names(); },
          "The constraints' margin columns, as _Stepper.margin_names.")
      .def_property_readonly(
          "varied_parameters", [](const VectorStepper& s) { return s.front().varied_names(); },
          "The parameters the scenario varies, as _Stepper.varied_parameters.")
      .def_property_readonly("plant_parameters", &VectorStepper::plant_parameters,
                             "{name: (count,) array}: _Stepper.plant_parameters per copy.")
      .def_property_readonly("margins", &VectorStepper::margins,
                             "(margins, hard), (count, columns) each: _Stepper.margins per copy.")
      .def(
          "violations",
          [](VectorStepper& s, std::size_t i) {
            const EpisodeStepper& copy = s.copy(i);
            return to_python(serialised(s.mutex(), [&] { return violations_of(copy); }));
          },
          py::arg("copy"), "Copy `copy`'s _Stepper.violations. IndexError beyond the copies.")
      .def(
          "trajectory",
          [](VectorStepper& s, std::size_t i) {
            const EpisodeStepper& copy = s.copy(i);
            std::vector<std::string> columns;
            std::size_t rows = 0;
            const std::vector<double> copied = serialised(s.mutex(), [&] {
              columns = copy.trajectory().columns();
              rows = copy.trajectory().rows();
              return copy_of(copy.trajectory().values());
            });
            return py::make_tuple(columns, matrix(rows, columns.size(), copied));
          },
          py::arg("copy"),
          "(columns, values) of copy `copy`'s episode so far (with record=True), as "
          "_Stepper.trajectory_columns and trajectory_values. IndexError beyond the copies.")
      .def_property_readonly("clipped", &VectorStepper::clipped_rows,
                             "Per copy: whether the last step's action was clipped.")
      .def("__len__", &VectorStepper::size, "The number of copies.");
  bind_agent_properties(vector,
                        [](const VectorStepper& s) -> const AgentInterface& { return s.agent(); });
}

}  // namespace gs::python
