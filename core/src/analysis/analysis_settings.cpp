// The experiment file's `analysis:` section (see steady_state.hpp):
//   analysis:
//     steady_state: {sweep: {Tc: [290, 450, 161]}, inputs: {Fin: 100}, disturbances: {Caf: 1},
//                    outputs: [Cb, Ca, T], initial_state: {V: 100}, continuation: false,
//                    integrator: {method: cvode_bdf}, interval: 1, tolerance: 1e-9, max_time: 1e4}
//     rga: {inputs: {Fin: 100, Tc: 302}, fixed_inputs: {}, outputs: [Cb, V], relative_step: 1e-3,
//           horizon: 10, disturbances, initial_state, integrator, interval, tolerance, max_time}
// A sweep: [start, stop, points] or {values: [...]}. `sweep` and `rga.inputs` are taken from the
// one file that writes them (an experiment's replaces its preset's); every other mapping merges
// key by key, as everywhere in an experiment. `integrator` layers over the experiment's.

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/engine/analysis/steady_state.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "sdk/plant_variable_names.hpp"

namespace gs {

namespace {

using detail::index_in;
using detail::names_of;
using detail::read_named_values;

/// The keys of a mapping that its uppermost layer gives. An experiment's mapping is merged key
/// by key over its preset's, which suits held values but not a sweep or the gain matrix's
/// columns: sweeping Fin in a file must not also sweep the preset's Tc, nor change its order.
std::vector<std::string> own_keys(const ConfigNode& node) {
  std::vector<std::string> keys = node.keys();
  if (keys.empty())
    return keys;
  const auto file = node[keys.front()].file();
  std::erase_if(keys, [&](const std::string& key) { return node[key].file() != file; });
  return keys;
}

double positive(const ConfigNode& node) {
  const double value = node.as_double();
  if (!(value > 0.0))
    node.fail_expected("a positive number");
  return value;
}

void check_input_value(const Plant& plant, std::size_t input, double value,
                       const ConfigNode& where) {
  const InputInfo& info = plant.inputs()[input];
  if (value < info.lower || value > info.upper) {
    where.fail(fmt::format("{} = {} is outside the bounds of input '{}' [{}, {}]", info.name, value,
                           info.name, info.lower, info.upper));
  }
}

/// The initial state the experiment's `plant.initial_state` gives (or the plant's default).
std::vector<double> experiment_initial_state(const Experiment& experiment) {
  const Plant& plant = experiment.plant();
  std::vector<double> state = plant.default_initial_state();
  if (auto initial = experiment.document()["plant"].find("initial_state")) {
    // Experiment::build has checked it already.
    if (initial->is_sequence()) {
      state = initial->as_doubles();
    } else {
      read_named_values(*initial, names_of(plant.states()), "state", state);
    }
  }
  return state;
}

std::vector<std::size_t> read_outputs(const ConfigNode& node, const Plant& plant) {
  if (!node.is_sequence() || node.size() == 0)
    node.fail_expected("a list of state names");
  std::vector<std::size_t> outputs;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const ConfigNode entry = node.at(i);
    const std::size_t index = index_in(names_of(plant.states()), entry.as_string(), entry, "state");
    if (std::find(outputs.begin(), outputs.end(), index) != outputs.end()) {
      entry.fail(fmt::format("'{}' is listed twice", entry.as_string()));
    }
    outputs.push_back(index);
  }
  return outputs;
}

/// The keys both sections share; `node` may be absent.
void read_common(const std::optional<ConfigNode>& node, const Experiment& experiment,
                 std::vector<double>& initial_state, OperatingConditions& conditions,
                 SteadyStateOptions& options, double default_tolerance) {
  const Plant& plant = experiment.plant();
  initial_state = experiment_initial_state(experiment);
  conditions.inputs = plant.nominal_inputs();
  conditions.disturbances = plant.nominal_disturbances();
  conditions.parameters = experiment.loop().parameters;
  options.integrator = experiment.integrator();
  options.interval = experiment.loop().dt;
  options.tolerance = default_tolerance;
  if (node) {
    if (auto initial = node->find("initial_state")) {
      read_named_values(*initial, names_of(plant.states()), "state", initial_state);
    }
    if (auto disturbances = node->find("disturbances")) {
      read_named_values(*disturbances, names_of(plant.disturbances()), "disturbance",
                        conditions.disturbances);
    }
    if (auto integrator = node->find("integrator")) {
      // Over the experiment's integrator section: `integrator: {method: cvode_bdf}` keeps its
      // tolerances.
      const auto base = experiment.document().find("integrator");
      options.integrator =
          parse_integrator_settings(base ? integrator->layered_over(*base) : *integrator);
    }
    if (auto interval = node->find("interval"))
      options.interval = positive(*interval);
    if (auto tolerance = node->find("tolerance"))
      options.tolerance = positive(*tolerance);
  }
  options.max_time = 1e4 * options.interval;
  if (node) {
    if (auto max_time = node->find("max_time"))
      options.max_time = positive(*max_time);
  }
}

/// `Tc: [start, stop, points]` or `Tc: {values: [...]}`.
SweepAxis read_axis(const ConfigNode& node, std::size_t input, const Plant& plant) {
  SweepAxis axis{input, {}};
  if (node.is_sequence()) {
    if (node.size() != 3)
      node.fail_expected("[start, stop, points] or {values: [...]}");
    const double start = node.at(0).as_double();
    const double stop = node.at(1).as_double();
    const std::size_t points = node.at(2).as_count(limits::sweep_points, "limits::sweep_points");
    if (points < 2)
      node.at(2).fail("expected at least 2 points");
    for (std::size_t k = 0; k < points; ++k) {
      // Computed from both ends so that the last value is exactly `stop`.
      const double s = static_cast<double>(k) / static_cast<double>(points - 1);
      axis.values.push_back(k + 1 == points ? stop : start + s * (stop - start));
    }
    check_input_value(plant, input, start, node.at(0));
    check_input_value(plant, input, stop, node.at(1));
  } else if (node.is_map()) {
    node.allow_only({"values"});
    const ConfigNode values = node["values"];
    axis.values = values.as_doubles();
    if (axis.values.empty())
      values.fail("expected at least one value");
    for (std::size_t k = 0; k < axis.values.size(); ++k) {
      check_input_value(plant, input, axis.values[k], values.at(k));
    }
  } else {
    node.fail_expected("[start, stop, points] or {values: [...]}");
  }
  return axis;
}

SteadyStateAnalysis parse_steady_state(const std::optional<ConfigNode>& node,
                                       const Experiment& experiment) {
  const Plant& plant = experiment.plant();
  const auto input_names = names_of(plant.inputs());
  SteadyStateAnalysis analysis;
  if (node) {
    if (!node->is_map())
      node->fail_expected("a mapping (see the analysis section's keys)");
    node->allow_only({"sweep", "inputs", "disturbances", "outputs", "initial_state", "continuation",
                      "integrator", "interval", "tolerance", "max_time"});
  }
  read_common(node, experiment, analysis.initial_state, analysis.conditions, analysis.options,
              1e-9);
  for (const std::size_t state : experiment.loop().controlled_states) {
    analysis.outputs.push_back(state);
  }
  const auto sweep = node ? node->find("sweep") : std::nullopt;
  if (sweep) {
    if (!sweep->is_map() || own_keys(*sweep).empty() || own_keys(*sweep).size() > 2) {
      sweep->fail_expected("a mapping from one or two input names to [start, stop, points]");
    }
    std::size_t grid_points = 1;
    for (const auto& key : own_keys(*sweep)) {
      const ConfigNode entry = (*sweep)[key];
      analysis.sweep.push_back(read_axis(entry, index_in(input_names, key, entry, "input"), plant));
      grid_points *= analysis.sweep.back().values.size();  // each axis is within the limit
      if (grid_points > limits::sweep_points) {
        entry.fail(
            fmt::format("the sweep's grid has {} points, more than the limit of {} "
                        "(limits::sweep_points)",
                        grid_points, limits::sweep_points));
      }
    }
  } else if (plant.input_count() > 0) {
    const InputInfo& first = plant.inputs().front();
    SweepAxis axis{0, {}};
    for (int k = 0; k <= 100; ++k)
      axis.values.push_back(first.lower + (first.upper - first.lower) * k / 100.0);
    analysis.sweep.push_back(axis);
  }
  if (node) {
    if (auto inputs = node->find("inputs")) {
      if (!inputs->is_map())
        inputs->fail_expected("a mapping from input names to numbers");
      for (const auto& key : inputs->keys()) {
        const ConfigNode entry = (*inputs)[key];
        const std::size_t index = index_in(input_names, key, entry, "input");
        const bool swept = std::any_of(analysis.sweep.begin(), analysis.sweep.end(),
                                       [&](const SweepAxis& a) { return a.input == index; });
        if (swept) {
          // Held by the preset and swept by the experiment file: the file's sweep wins. Anything
          // else (one file, or a held value that a preset's sweep would ignore) is refused.
          const bool preset_value_under_own_sweep =
              sweep && entry.file() != experiment.document().file() &&
              (*sweep)[own_keys(*sweep).front()].file() == experiment.document().file();
          if (!preset_value_under_own_sweep) {
            entry.fail(fmt::format("input '{}' is swept; it cannot also be held", key));
          }
          continue;
        }
        analysis.conditions.inputs[index] = entry.as_double();
        check_input_value(plant, index, analysis.conditions.inputs[index], entry);
      }
    }
    if (auto outputs = node->find("outputs"))
      analysis.outputs = read_outputs(*outputs, plant);
    analysis.continuation = node->get_bool("continuation", false);
  }
  return analysis;
}

RgaAnalysis parse_rga(const std::optional<ConfigNode>& node, const Experiment& experiment) {
  const Plant& plant = experiment.plant();
  const auto input_names = names_of(plant.inputs());
  RgaAnalysis analysis;
  if (node) {
    if (!node->is_map())
      node->fail_expected("a mapping (see the analysis section's keys)");
    node->allow_only({"inputs", "fixed_inputs", "outputs", "relative_step", "horizon",
                      "disturbances", "initial_state", "integrator", "interval", "tolerance",
                      "max_time"});
  }
  // A gain is a difference of two steady states over a step of relative_step (1e-3): a state
  // error of e gives a gain error of about e / 1e-3, so the states must settle far more finely
  // than the gains are wanted. 1e-13 gives four_tank's RGA to about 1e-7 (docs/plants.md).
  read_common(node, experiment, analysis.initial_state, analysis.conditions, analysis.options,
              1e-13);
  for (const std::size_t state : experiment.loop().controlled_states) {
    analysis.gains.outputs.push_back(state);
  }
  const auto inputs = node ? node->find("inputs") : std::nullopt;
  if (inputs) {
    // The matrix's columns, in the order written (in one file: see own_keys).
    if (!inputs->is_map() || own_keys(*inputs).empty()) {
      inputs->fail_expected("a mapping from input names to their operating values");
    }
    for (const auto& key : own_keys(*inputs)) {
      const ConfigNode entry = (*inputs)[key];
      const std::size_t index = index_in(input_names, key, entry, "input");
      analysis.conditions.inputs[index] = entry.as_double();
      check_input_value(plant, index, analysis.conditions.inputs[index], entry);
      analysis.gains.inputs.push_back(index);
    }
  } else {
    for (std::size_t i = 0; i < plant.input_count(); ++i)
      analysis.gains.inputs.push_back(i);
  }
  if (node) {
    if (auto fixed = node->find("fixed_inputs")) {
      read_named_values(*fixed, input_names, "input", analysis.conditions.inputs);
      for (const auto& key : fixed->keys()) {
        const std::size_t index = index_in(input_names, key, (*fixed)[key], "input");
        if (std::find(analysis.gains.inputs.begin(), analysis.gains.inputs.end(), index) !=
            analysis.gains.inputs.end()) {
          (*fixed)[key].fail(
              fmt::format("input '{}' is a column of the gain matrix (rga.inputs); "
                          "it cannot also be fixed",
                          key));
        }
        check_input_value(plant, index, analysis.conditions.inputs[index], (*fixed)[key]);
      }
    }
    if (auto outputs = node->find("outputs"))
      analysis.gains.outputs = read_outputs(*outputs, plant);
    if (auto step = node->find("relative_step"))
      analysis.gains.relative_step = positive(*step);
    // `horizon: null` asks for true steady-state gains over a preset that sets a horizon.
    if (auto horizon = node->find("horizon"); horizon && !horizon->is_null()) {
      analysis.gains.horizon = positive(*horizon);
    }
  }
  // Without a section the defaults may not be square (one controlled variable, two inputs):
  // that is an error only when the RGA is asked for, not when the steady states are.
  if (node && analysis.gains.outputs.size() != analysis.gains.inputs.size()) {
    node->fail(
        fmt::format("the RGA needs as many outputs as inputs, found {} output(s) and {} input(s)",
                    analysis.gains.outputs.size(), analysis.gains.inputs.size()));
  }
  return analysis;
}

}  // namespace

AnalysisSettings parse_analysis(const ConfigNode& node, const Experiment& experiment) {
  if (!node.is_null()) {
    if (!node.is_map())
      node.fail_expected("a mapping with keys steady_state, rga");
    node.allow_only({"steady_state", "rga"});
  }
  const auto section = [&](const char* key) -> std::optional<ConfigNode> {
    if (node.is_null())
      return std::nullopt;
    auto found = node.find(key);
    // `steady_state:` with nothing under it means "all defaults".
    if (found && found->is_null())
      return std::nullopt;
    return found;
  };
  AnalysisSettings settings;
  settings.steady_state = parse_steady_state(section("steady_state"), experiment);
  settings.rga = parse_rga(section("rga"), experiment);
  return settings;
}

AnalysisSettings analysis_settings(const Experiment& experiment) {
  if (auto node = experiment.document().find("analysis"))
    return parse_analysis(*node, experiment);
  return parse_analysis(ConfigNode::parse("", "(no analysis section)"), experiment);
}

}  // namespace gs
