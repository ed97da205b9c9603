// The step-by-step episode (gs::EpisodeStepper) behind gainsched.Env and gainsched.VectorEnv:
// one environment, or a batch of them stepped in one call, with the GIL released while C++
// integrates.
#include <memory>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "gainsched/episode_stepper.hpp"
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
                 record) {}

  const AgentInterface& agent() const { return *agent_; }
  EpisodeStepper& stepper() { return stepper_; }
  const EpisodeStepper& stepper() const { return stepper_; }

 private:
  SharedExperiment experiment_;
  std::shared_ptr<const AgentInterface> agent_;
  EpisodeStepper stepper_;
};

/// B environments of one experiment and scenario, stepped together.
class VectorStepper {
 public:
  VectorStepper(const SharedExperiment& experiment, std::size_t count, const std::string& scenario,
                const std::string& action, const std::string& like, bool noise) {
    if (count == 0)
      throw py::value_error("a vector environment needs at least 1 environment");
    for (std::size_t i = 0; i < count; ++i)
      steppers_.push_back(
          std::make_unique<Stepper>(experiment, scenario, action, like, noise, false));
  }
  std::size_t size() const { return steppers_.size(); }
  const AgentInterface& agent() const { return steppers_.front()->agent(); }

  py::array_t<double> reset(const std::vector<std::uint64_t>& seeds) {
    if (seeds.size() != steppers_.size()) {
      throw py::value_error(
          fmt::format("{} seeds for {} environments", seeds.size(), steppers_.size()));
    }
    {
      py::gil_scoped_release release;
      for (std::size_t i = 0; i < steppers_.size(); ++i)
        steppers_[i]->stepper().reset(seeds[i]);
    }
    return observations();
  }

  py::tuple step(const py::object& actions) {
    const std::size_t count = steppers_.size();
    const std::size_t width = agent().action_size();
    const Array array = action_array(actions, count, width);
    py::array_t<double> costs(static_cast<py::ssize_t>(count));
    py::array_t<bool> terminated(static_cast<py::ssize_t>(count));
    double* cost = costs.mutable_data();
    bool* done = terminated.mutable_data();
    const double* data = array.data();
    {
      py::gil_scoped_release release;
      for (std::size_t i = 0; i < count; ++i) {
        const auto result =
            steppers_[i]->stepper().step(std::span<const double>(data + i * width, width));
        cost[i] = result.cost;
        done[i] = result.terminated;
      }
    }
    return py::make_tuple(observations(), costs, terminated);
  }

 private:
  py::array_t<double> observations() const {
    const std::size_t width = agent().observation_size();
    py::array_t<double> obs(
        {static_cast<py::ssize_t>(steppers_.size()), static_cast<py::ssize_t>(width)});
    double* out = obs.mutable_data();
    for (std::size_t i = 0; i < steppers_.size(); ++i) {
      const auto seen = steppers_[i]->stepper().observation();
      if (seen.empty())
        std::fill(out + i * width, out + (i + 1) * width, 0.0);
      else
        std::copy(seen.begin(), seen.end(), out + i * width);
    }
    return obs;
  }

  std::vector<std::unique_ptr<Stepper>> steppers_;
};

template <typename Class, typename Get>
void bind_agent_properties(Class& c, Get&& agent_of) {
  c.def_property_readonly(
       "observation_names",
       [agent_of](const typename Class::type& s) { return agent_of(s).observation_names(); })
      .def_property_readonly(
          "action_names",
          [agent_of](const typename Class::type& s) { return agent_of(s).action_names(); })
      .def_property_readonly("action_mode",
                             [agent_of](const typename Class::type& s) {
                               return agent_of(s).mode() == ActionMode::inputs ? "inputs"
                                                                               : "pid_gains";
                             })
      .def_property_readonly("action_lower",
                             [agent_of](const typename Class::type& s) {
                               return to_array(agent_of(s).action_lower());
                             })
      .def_property_readonly("action_upper", [agent_of](const typename Class::type& s) {
        return to_array(agent_of(s).action_upper());
      });
}

}  // namespace

void bind_environment(py::module_& m) {
  py::class_<Stepper> stepper(m, "_Stepper");
  stepper
      .def(py::init<SharedExperiment, const std::string&, const std::string&, const std::string&,
                    bool, bool>(),
           py::arg("experiment"), py::arg("scenario") = "", py::arg("action") = "inputs",
           py::arg("like") = "", py::arg("noise") = true, py::arg("record") = false)
      .def("reset",
           [](Stepper& s, std::uint64_t seed) {
             {
               py::gil_scoped_release release;
               s.stepper().reset(seed);
             }
             return to_array(s.stepper().observation());
           })
      .def("step",
           [](Stepper& s, const py::object& action) {
             const Array array = action_array(action, 0, s.agent().action_size());
             EpisodeStepper::StepResult result;
             {
               py::gil_scoped_release release;
               result =
                   s.stepper().step(std::span<const double>(array.data(), s.agent().action_size()));
             }
             // After the last step there is no next observation: zeros stand for it.
             const std::vector<double> none(result.terminated ? s.agent().observation_size() : 0);
             const auto observation =
                 result.terminated ? std::span<const double>(none) : s.stepper().observation();
             return py::make_tuple(to_array(observation), result.cost, result.terminated);
           })
      .def_property_readonly("sub_episode",
                             [](const Stepper& s) { return s.stepper().sub_episode(); })
      .def_property_readonly("steps_taken",
                             [](const Stepper& s) { return s.stepper().steps_taken(); })
      .def_property_readonly("total_steps",
                             [](const Stepper& s) { return s.stepper().scenario().total_steps(); })
      .def_property_readonly("scenario",
                             [](const Stepper& s) { return s.stepper().scenario().name; })
      .def_property_readonly("noise", [](const Stepper& s) { return s.stepper().noise(); })
      .def_property_readonly("state",
                             [](const Stepper& s) { return to_array(s.stepper().state()); })
      .def_property_readonly("last_inputs",
                             [](const Stepper& s) { return to_array(s.stepper().last_inputs()); })
      .def_property_readonly("trajectory_columns",
                             [](const Stepper& s) { return s.stepper().trajectory().columns(); })
      .def_property_readonly("trajectory_values", [](const Stepper& s) {
        const Trajectory& t = s.stepper().trajectory();
        py::array_t<double> values(
            {static_cast<py::ssize_t>(t.rows()), static_cast<py::ssize_t>(t.columns().size())});
        std::copy(t.values().begin(), t.values().end(), values.mutable_data());
        return values;
      });
  bind_agent_properties(stepper,
                        [](const Stepper& s) -> const AgentInterface& { return s.agent(); });

  py::class_<VectorStepper> vector(m, "_VectorStepper");
  vector
      .def(py::init<const SharedExperiment&, std::size_t, const std::string&, const std::string&,
                    const std::string&, bool>(),
           py::arg("experiment"), py::arg("count"), py::arg("scenario") = "",
           py::arg("action") = "inputs", py::arg("like") = "", py::arg("noise") = true)
      .def("reset", &VectorStepper::reset)
      .def("step", &VectorStepper::step)
      .def("__len__", &VectorStepper::size);
  bind_agent_properties(vector,
                        [](const VectorStepper& s) -> const AgentInterface& { return s.agent(); });
}

}  // namespace gs::python
