// An experiment's plant from Python: its declared variables and its physics,
// derivatives(t, x, u, d, p) and the Jacobian, one point or a batch of points (rows) per call.
#include <cmath>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "gainsched/error.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plant_derivatives.hpp"
#include "gainsched/plugin_loader.hpp"

namespace gs::python {

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A (count,) vector or a (rows, count) batch; `fallback` when None. Rows of 1 broadcast.
struct Operand {
  Array values;
  std::size_t rows = 1;
  bool batched = false;
};

Operand operand(const py::object& given, const std::vector<double>& fallback, std::size_t count,
                const char* name) {
  Operand result;
  if (given.is_none()) {
    result.values = Array(static_cast<py::ssize_t>(fallback.size()), fallback.data());
  } else {
    result.values = Array::ensure(given);
    if (!result.values)
      throw py::value_error(fmt::format("{}: expected an array of numbers", name));
  }
  const auto& values = result.values;
  if (values.ndim() == 2) {
    result.batched = true;
    result.rows = static_cast<std::size_t>(values.shape(0));
  }
  const std::size_t columns =
      values.ndim() == 0 ? 1 : static_cast<std::size_t>(values.shape(values.ndim() - 1));
  if (values.ndim() > 2 || columns != count) {
    throw py::value_error(
        fmt::format("{}: expected {} values (shape ({},) or (batch, {})), got an array of shape {}",
                    name, count, count, count, shape_of(values)));
  }
  return result;
}

std::size_t batch_size(std::initializer_list<const Operand*> operands) {
  std::size_t rows = 1;
  for (const Operand* o : operands) {
    if (!o->batched || o->rows == 1)
      continue;
    if (rows != 1 && rows != o->rows)
      throw py::value_error(fmt::format("batches of {} and {} rows do not match", rows, o->rows));
    rows = o->rows;
  }
  return rows;
}

std::span<const double> row(const Operand& o, std::size_t index, std::size_t count) {
  const std::size_t r = o.batched && o.rows > 1 ? index : 0;
  return {o.values.data() + r * count, count};
}

bool any_batched(std::initializer_list<const Operand*> operands) {
  for (const Operand* o : operands)
    if (o->batched)
      return true;
  return false;
}

template <typename Evaluate>
void call_plant(const PythonPlant& plant, const char* what, Evaluate&& evaluate) {
  try {
    evaluate();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw PluginFailure(
        fmt::format("plant plugin '{}' failed in {}: {}", plant.plugin(), what, e.what()));
  }
}

/// What evaluate() computes: f, or its derivative with respect to x, u or d.
enum class Wanted { derivatives, by_states, by_inputs, by_disturbances };

Wanted jacobian_of(const std::string& wrt) {
  if (wrt == "x")
    return Wanted::by_states;
  if (wrt == "u")
    return Wanted::by_inputs;
  if (wrt == "d")
    return Wanted::by_disturbances;
  throw py::value_error(fmt::format("wrt='{}': expected 'x', 'u' or 'd'", wrt));
}

// One function for the derivatives (width n) and the Jacobians (n x m, column-major in C++,
// returned as [row][column] so that J[i, j] = d f_i / d v_j); gs::state_jacobian and its
// siblings use the plant's analytic Jacobian when it has one, differences otherwise.
py::array evaluate(const PythonPlant& self, double t, const py::object& x, const py::object& u,
                   const py::object& d, const py::object& p, Wanted wanted) {
  const Plant& plant = self.plant();
  const std::size_t n = plant.state_count();
  const Operand xs = operand(x, plant.default_initial_state(), n, "x");
  const Operand us = operand(u, plant.nominal_inputs(), plant.input_count(), "u");
  const Operand ds = operand(d, plant.nominal_disturbances(), plant.disturbance_count(), "d");
  const Operand ps = operand(p, self.experiment_parameters(), plant.parameter_count(), "p");
  const bool jacobian = wanted != Wanted::derivatives;
  const std::size_t columns = wanted == Wanted::by_inputs         ? plant.input_count()
                              : wanted == Wanted::by_disturbances ? plant.disturbance_count()
                                                                  : n;
  const std::size_t rows = batch_size({&xs, &us, &ds, &ps});
  const bool batched = any_batched({&xs, &us, &ds, &ps});
  const std::size_t width = jacobian ? n * columns : n;
  std::vector<double> out(rows * width);
  {
    py::gil_scoped_release release;
    std::vector<double> column_major(jacobian ? n * columns : 0);
    std::vector<double> scratch(jacobian ? derivative_scratch_size(plant) : 0);
    call_plant(self, jacobian ? "jacobian()" : "derivatives()", [&] {
      for (std::size_t r = 0; r < rows; ++r) {
        const PlantInputs held{row(us, r, plant.input_count()),
                               row(ds, r, plant.disturbance_count()),
                               row(ps, r, plant.parameter_count())};
        const std::span<double> target(out.data() + r * width, width);
        const auto state = row(xs, r, n);
        switch (wanted) {
          case Wanted::derivatives:
            plant.derivatives(t, state, held, target);
            continue;
          case Wanted::by_states:
            state_jacobian(plant, t, state, held, column_major, scratch);
            break;
          case Wanted::by_inputs:
            input_jacobian(plant, t, state, held, column_major, scratch);
            break;
          case Wanted::by_disturbances:
            disturbance_jacobian(plant, t, state, held, column_major, scratch);
            break;
        }
        for (std::size_t i = 0; i < n; ++i)
          for (std::size_t j = 0; j < columns; ++j)
            target[i * columns + j] = column_major[j * n + i];
      }
    });
  }
  std::vector<py::ssize_t> shape;
  if (batched)
    shape.push_back(static_cast<py::ssize_t>(rows));
  shape.push_back(static_cast<py::ssize_t>(n));
  if (jacobian)
    shape.push_back(static_cast<py::ssize_t>(columns));
  py::array_t<double> result(shape);
  std::copy(out.begin(), out.end(), result.mutable_data());
  return result;
}

template <typename Info, typename Fill>
py::list describe(const std::vector<Info>& infos, Fill&& fill) {
  py::list list;
  for (const auto& info : infos) {
    py::dict entry;
    entry["name"] = info.name;
    entry["unit"] = info.unit;
    entry["description"] = info.description;
    fill(info, entry);
    list.append(entry);
  }
  return list;
}

}  // namespace

void bind_plant(py::module_& m) {
  py::class_<PythonPlant>(m, "Plant",
                          R"doc(An experiment's plant: dx/dt = f(t, x, u, d; p), stateless.

Obtained as Experiment.plant (it cannot be constructed); it keeps its experiment alive. Its
states, inputs, disturbances and parameters describe the plant plugin's declarations.
)doc")
      .def_property_readonly("plugin", &PythonPlant::plugin,
                             "str: the plant plugin's name or path (plant.plugin).")
      .def_property_readonly(
          "time_unit", [](const PythonPlant& p) { return std::string(p.plant().time_unit()); },
          "str: the unit of t and dt (\"s\", \"min\", ...).")
      .def_property_readonly(
          "has_jacobian", [](const PythonPlant& p) { return p.plant().has_jacobian(); },
          "bool: whether the plant has an analytic Jacobian (jacobian() uses differences "
          "otherwise).")
      .def_property_readonly(
          "states",
          [](const PythonPlant& p) {
            return describe(p.plant().states(), [](const StateInfo& s, py::dict& e) {
              e["initial"] = s.initial;
              e["lower"] = s.lower;
              e["upper"] = s.upper;
            });
          },
          "list of dict: per state, name, unit, description, initial, lower "
          "and upper.")
      .def_property_readonly(
          "inputs",
          [](const PythonPlant& p) {
            return describe(p.plant().inputs(), [](const InputInfo& s, py::dict& e) {
              e["lower"] = s.lower;
              e["upper"] = s.upper;
              e["nominal"] = s.nominal;
            });
          },
          "list of dict: per input, name, unit, description, lower, upper "
          "and nominal.")
      .def_property_readonly(
          "disturbances",
          [](const PythonPlant& p) {
            return describe(p.plant().disturbances(), [](const DisturbanceInfo& s, py::dict& e) {
              e["nominal"] = s.nominal;
            });
          },
          "list of dict: per disturbance, name, unit, description and "
          "nominal.")
      .def_property_readonly(
          "parameters",
          [](const PythonPlant& p) {
            const auto& values = p.experiment_parameters();
            py::list list =
                describe(p.plant().parameters(), [](const ParameterInfo& s, py::dict& e) {
                  e["default"] = s.default_value;
                  e["lower"] = s.lower;
                  e["upper"] = s.upper;
                });
            for (std::size_t i = 0; i < values.size(); ++i)
              list[i].cast<py::dict>()["value"] = values[i];
            return list;
          },
          "list of dict: per parameter, name, unit, description, default, the declared range "
          "lower and upper (values outside it are refused) and value (the experiment's: the "
          "nominal model).")
      .def(
          "derivatives",
          [](const PythonPlant& p, double t, const py::object& x, const py::object& u,
             const py::object& d, const py::object& params) {
            return evaluate(p, t, x, u, d, params, Wanted::derivatives);
          },
          py::arg("t"), py::arg("x"), py::arg("u") = py::none(), py::arg("d") = py::none(),
          py::arg("p") = py::none(),
          R"doc(dx/dt = f(t, x, u, d; p).

Args:
    t (float): the time.
    x (array_like): the state, or a batch of states (one per row).
    u (array_like or None): the inputs; None: the nominal ones.
    d (array_like or None): the disturbances; None: the nominal ones.
    p (array_like or None): the parameters; None: the experiment's.
    Any array may be a batch of rows (the others are then repeated).

Returns:
    numpy.ndarray: dx/dt, shape (states,), or (rows, states) for a batch.

Raises:
    ValueError: an argument is not an array of numbers, has the wrong length, or batches of
        different rows.
    PluginFailure: the plant threw or returned non-finite values.
)doc")
      .def(
          "jacobian",
          [](const PythonPlant& p, double t, const py::object& x, const py::object& u,
             const py::object& d, const py::object& params,
             const std::string& wrt) { return evaluate(p, t, x, u, d, params, jacobian_of(wrt)); },
          py::arg("t"), py::arg("x"), py::arg("u") = py::none(), py::arg("d") = py::none(),
          py::arg("p") = py::none(), py::arg("wrt") = "x",
          R"doc(The Jacobian of f: J[i, j] = d f_i / d v_j.

The plant's analytic Jacobian where it has one (has_jacobian), differences otherwise
(gainsched/plant_derivatives.hpp).

Args:
    t, x, u, d, p: as for derivatives().
    wrt (str): "x" (df/dx), "u" (df/du) or "d" (df/dd).

Returns:
    numpy.ndarray: shape (states, len(v)), or (rows, states, len(v)) for a batch.

Raises:
    ValueError: a bad array (as for derivatives()) or wrt not one of "x", "u", "d".
    PluginFailure: the plant threw or returned non-finite values.
)doc");
}

}  // namespace gs::python
