#include "controllers.hpp"

#include <algorithm>
#include <memory>

#include <fmt/format.h>
#include <pybind11/numpy.h>

#include "gainsched/engine/loop/episode_stepper.hpp"
#include "gainsched/engine/study/policy_file.hpp"
#include "gainsched/error.hpp"

namespace gs::python {

namespace {

/// A Python object whose last reference may be dropped on a thread without the GIL.
std::shared_ptr<py::object> hold(const py::object& object) {
  return std::shared_ptr<py::object>(new py::object(object), [](py::object* held) {
    py::gil_scoped_acquire acquire;
    delete held;
  });
}

AgentController::Policy python_policy(const py::object& callable,
                                      std::shared_ptr<Interruption> interruption) {
  auto held = hold(callable);
  return [held, interruption](std::span<const double> observation, std::span<double> action) {
    py::gil_scoped_acquire acquire;
    py::array_t<double> seen(static_cast<py::ssize_t>(observation.size()), observation.data());
    py::object returned;
    try {
      returned = (*held)(seen);
    } catch (const py::error_already_set& error) {
      interruption->keep_if_not_exception(error);
      throw;
    }
    const auto chosen =
        py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(returned);
    if (!chosen || static_cast<std::size_t>(chosen.size()) != action.size()) {
      throw std::invalid_argument(fmt::format(
          "the Python policy returned {} where {} numbers were expected",
          chosen ? fmt::format("{} values", chosen.size()) : "no array of numbers", action.size()));
    }
    std::copy(chosen.data(), chosen.data() + action.size(), action.begin());
  };
}

}  // namespace

LoopController make_controller(const Experiment& experiment, const py::object& controller,
                               const std::string& fallback, const std::string& policy,
                               const std::string& action, const std::string& like,
                               bool allow_foreign_policy) {
  if (!controller.is_none() && PyCallable_Check(controller.ptr())) {
    if (!policy.empty())
      throw ConfigError(
          "policy= loads weights into one of the experiment's controllers, not "
          "into a Python callable");
    auto agent =
        std::make_shared<const AgentInterface>(experiment, parse_action_mode(action), like);
    auto interruption = std::make_shared<Interruption>();
    return {"python",
            PluginPtr<Controller>(
                nullptr,
                std::make_unique<AgentController>(agent, python_policy(controller, interruption)),
                "python"),
            interruption};
  }
  const std::string name = controller.is_none() ? fallback : controller.cast<std::string>();
  auto created = experiment.create_controller(name);
  if (!policy.empty()) {
    PolicyLoadOptions load;
    load.allow_foreign = allow_foreign_policy;
    load.warn = [](const std::string& text) {
      py::gil_scoped_acquire acquire;
      PyErr_WarnEx(PyExc_UserWarning, text.c_str(), 1);
    };
    load_policy(experiment, name, created, read_policy_file(policy), policy, load);
  }
  return {name, std::move(created), std::make_shared<Interruption>()};
}

}  // namespace gs::python
