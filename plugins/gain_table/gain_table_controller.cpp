// Industrial gain scheduling: PID gains tabulated at a few breakpoints of a scheduling variable,
// interpolated linearly between them and held at the end values outside them.
//
// settings:
//   schedule_on: {setpoint: Cb} | {measurement: T}   (required) the scheduling variable: the
//       setpoint in force at the step (not the lagged one a policy is shown), or the latest
//       measurement of a plant state.
//   breakpoints: [0.1, 0.4, 0.8]       (required) strictly increasing; one breakpoint makes a
//       fixed-gain PID.
//   form, derivative_sign, tau_i_offset, parameterisation: as for the pid plugin.
//       parameterisation: physical (the tunable parameters are the table entries themselves,
//       within the loop's bounds) | normalised (each entry is a in [-1, 1] mapped linearly onto
//       the loop's bounds). Either way the YAML gives the table in physical units.
//   loops:
//     - measured: Cb
//       input: Tc
//       bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}   (required when normalised)
//       table: {kp: [...], tau_i: [...], tau_d: [...]}   (one value per breakpoint)
//
// Parameters: loop by loop, gain by gain (kp, tau_i, tau_d), breakpoint by breakpoint, named
// "Cb.kp[0]", "Cb.kp[1]", ... Signals: the interpolated gains used (kp_Cb, tau_i_Cb, ...).
#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/controller.hpp"
#include "gainsched/error.hpp"
#include "gainsched/pid_law.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plugin.hpp"

namespace gs::plugins {
namespace {

constexpr std::array<const char*, 3> kGainNames{"kp", "tau_i", "tau_d"};
// As the pid plugin's: wide, but finite so that an optimizer has a box to search.
constexpr std::array<std::array<double, 2>, 3> kDefaultBounds{
    {{-100.0, 100.0}, {0.01, 1000.0}, {0.0, 100.0}}};

class GainTableController final : public Controller {
 public:
  explicit GainTableController(const ControllerArgs& args) {
    const ConfigNode& s = args.settings;
    s.allow_only({"schedule_on", "breakpoints", "form", "parameterisation", "derivative_sign",
                  "tau_i_offset", "loops"});
    read_schedule(s["schedule_on"], args);
    const PidOptions options = read_options(s);

    const ConfigNode breakpoints = s["breakpoints"];
    breakpoints_ = breakpoints.as_doubles();
    if (breakpoints_.empty())
      breakpoints.fail("expected at least one breakpoint");
    for (std::size_t i = 1; i < breakpoints_.size(); ++i) {
      if (!(breakpoints_[i - 1] < breakpoints_[i])) {
        breakpoints.at(i).fail(fmt::format("breakpoints must increase strictly, found {} after {}",
                                           breakpoints_[i], breakpoints_[i - 1]));
      }
    }
    const std::size_t points = breakpoints_.size();

    const ConfigNode loops = s["loops"];
    if (!loops.is_sequence() || loops.size() == 0)
      loops.fail("expected at least one loop");
    std::vector<PidLoop> pid_loops;
    std::vector<bool> input_used(args.plant.input_count(), false);
    std::vector<double> initial;
    for (std::size_t i = 0; i < loops.size(); ++i) {
      const ConfigNode loop = loops.at(i);
      loop.allow_only({"measured", "input", "bounds", "table"});
      const ConfigNode measured = loop["measured"];
      const std::string measured_name = measured.as_string();
      PidLoop pid_loop;
      pid_loop.setpoint_index = args.loop.controlled_index(measured_name, measured);
      pid_loop.state_index = args.loop.controlled_states[pid_loop.setpoint_index];
      const ConfigNode input = loop["input"];
      try {
        pid_loop.input_index = args.plant.input_index(input.as_string());
      } catch (const ConfigError& e) {
        input.fail(e.what());
      }
      if (input_used[pid_loop.input_index]) {
        input.fail(
            fmt::format("input '{}' is already manipulated by another loop", input.as_string()));
      }
      input_used[pid_loop.input_index] = true;
      pid_loops.push_back(pid_loop);

      const auto bounds = loop.find("bounds");
      if (bounds)
        bounds->allow_only({"kp", "tau_i", "tau_d"});
      const ConfigNode table = loop["table"];
      table.allow_only({"kp", "tau_i", "tau_d"});
      for (std::size_t g = 0; g < kGainNames.size(); ++g) {
        double low = kDefaultBounds[g][0];
        double high = kDefaultBounds[g][1];
        if (bounds && bounds->has(kGainNames[g])) {
          const ConfigNode range = (*bounds)[kGainNames[g]];
          const auto values = range.as_doubles();
          if (values.size() != 2)
            range.fail_expected("[low, high]");
          low = values[0];
          high = values[1];
          if (!(low < high)) {
            range.fail(fmt::format("expected low < high, found [{}, {}]", low, high));
          }
        } else if (normalised_) {
          loop.fail(fmt::format("normalised gains need bounds.{} for this loop", kGainNames[g]));
        }
        if (g == 1 && low + options.tau_i_offset <= 0.0) {
          (bounds && bounds->has("tau_i") ? (*bounds)["tau_i"] : loop)
              .fail(fmt::format("tau_i may reach {} but tau_i + tau_i_offset must stay positive "
                                "(tau_i_offset is {})",
                                low, options.tau_i_offset));
        }
        const ConfigNode column = table[kGainNames[g]];
        const auto values = column.as_doubles();
        if (values.size() != points) {
          column.fail(fmt::format("expected {} values (one per breakpoint), found {}", points,
                                  values.size()));
        }
        for (std::size_t p = 0; p < points; ++p) {
          if (values[p] < low || values[p] > high) {
            column.at(p).fail(
                fmt::format("{} is outside its bounds [{}, {}]", values[p], low, high));
          }
          space_.names.push_back(fmt::format("{}.{}[{}]", measured_name, kGainNames[g], p));
          space_.lower.push_back(normalised_ ? -1.0 : low);
          space_.upper.push_back(normalised_ ? 1.0 : high);
          gain_low_.push_back(low);
          gain_high_.push_back(high);
          initial.push_back(normalised_ ? to_unit_interval(values[p], low, high) : values[p]);
        }
        signal_names_.push_back(fmt::format("{}_{}", kGainNames[g], measured_name));
      }
    }
    std::vector<double> lower;
    std::vector<double> upper;
    for (const auto& u : args.plant.inputs()) {
      lower.push_back(u.lower);
      upper.push_back(u.upper);
    }
    layer_ = PidLayer(std::move(pid_loops), options, std::move(lower), std::move(upper));
    gains_.resize(layer_.loops().size());
    signals_.assign(signal_names_.size(), 0.0);
    table_.assign(space_.size(), 0.0);
    set_parameters(initial);
  }

  std::unique_ptr<Controller> clone() const override {
    return std::make_unique<GainTableController>(*this);
  }
  std::size_t history_depth() const override { return 1; }
  void reset() override { layer_.reset(); }

  void compute(const Observation& observation, std::span<double> inputs) override {
    const double x = schedule_on_setpoint_ ? observation.setpoint()[schedule_index_]
                                           : observation.measurement(0)[schedule_index_];
    // Segment [lo, lo + 1] and the weight of its upper end; outside the breakpoints the nearest
    // end's gains hold (weight 0 on a one-point segment).
    std::size_t lo = 0;
    double w = 0.0;
    const std::size_t points = breakpoints_.size();
    if (x >= breakpoints_.back()) {
      lo = points - 1;
    } else if (x > breakpoints_.front()) {
      lo = static_cast<std::size_t>(std::upper_bound(breakpoints_.begin(), breakpoints_.end(), x) -
                                    breakpoints_.begin()) -
           1;
      w = (x - breakpoints_[lo]) / (breakpoints_[lo + 1] - breakpoints_[lo]);
    }
    for (std::size_t g = 0; g < signals_.size(); ++g) {
      const double* column = table_.data() + g * points;
      signals_[g] = w == 0.0 ? column[lo] : (1.0 - w) * column[lo] + w * column[lo + 1];
    }
    for (std::size_t loop = 0; loop < gains_.size(); ++loop) {
      gains_[loop] = PidGains{signals_[3 * loop], signals_[3 * loop + 1], signals_[3 * loop + 2]};
    }
    layer_.compute(observation, gains_, inputs);
  }

  std::vector<std::string> signal_names() const override { return signal_names_; }
  std::span<const double> signals() const override { return signals_; }

  ParameterSpace parameter_space() const override { return space_; }
  std::vector<double> parameters() const override { return parameters_; }
  void set_parameters(std::span<const double> values) override {
    if (values.size() != space_.size()) {
      throw ConfigError(
          fmt::format("gain_table: expected {} parameters, got {}", space_.size(), values.size()));
    }
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (!std::isfinite(values[i])) {
        throw ConfigError(
            fmt::format("gain_table: parameter {} ({}) is not finite", i, space_.names[i]));
      }
    }
    parameters_.assign(values.begin(), values.end());
    for (std::size_t i = 0; i < values.size(); ++i) {
      table_[i] =
          normalised_ ? from_unit_interval(values[i], gain_low_[i], gain_high_[i]) : values[i];
    }
  }

 private:
  void read_schedule(const ConfigNode& node, const ControllerArgs& args) {
    node.allow_only({"setpoint", "measurement"});
    const bool setpoint = node.has("setpoint");
    if (setpoint == node.has("measurement")) {
      node.fail_expected(
          "exactly one of {setpoint: <controlled variable>} or "
          "{measurement: <state>}");
    }
    schedule_on_setpoint_ = setpoint;
    if (setpoint) {
      const ConfigNode name = node["setpoint"];
      schedule_index_ = args.loop.controlled_index(name.as_string(), name);
    } else {
      const ConfigNode name = node["measurement"];
      try {
        schedule_index_ = args.plant.state_index(name.as_string());
      } catch (const ConfigError& e) {
        name.fail(e.what());
      }
    }
  }

  PidOptions read_options(const ConfigNode& s) {
    PidOptions options;
    if (auto form = s.find("form")) {
      options.form = form->as_choice({"velocity", "position"}) == "velocity" ? PidForm::velocity
                                                                             : PidForm::position;
    }
    if (auto p = s.find("parameterisation")) {
      normalised_ = p->as_choice({"physical", "normalised"}) == "normalised";
    }
    if (auto sign = s.find("derivative_sign")) {
      options.derivative_sign = sign->as_double();
      if (options.derivative_sign != 1.0 && options.derivative_sign != -1.0) {
        sign->fail_expected("1 or -1");
      }
    }
    if (auto offset = s.find("tau_i_offset")) {
      options.tau_i_offset = offset->as_double();
      if (options.tau_i_offset < 0.0)
        offset->fail_expected("a non-negative number");
    }
    return options;
  }

  bool schedule_on_setpoint_ = true;
  std::size_t schedule_index_ = 0;  // setpoint index or plant state index
  bool normalised_ = false;
  std::vector<double> breakpoints_;
  PidLayer layer_;
  ParameterSpace space_;
  std::vector<double> gain_low_;  // per parameter
  std::vector<double> gain_high_;
  std::vector<double> parameters_;
  // The physical table, in parameter order: column (loop, gain) g holds breakpoints
  // [g * points, (g + 1) * points).
  std::vector<double> table_;
  std::vector<PidGains> gains_;
  std::vector<std::string> signal_names_;
  std::vector<double> signals_;  // the interpolated gains, loop by loop
};

}  // namespace
}  // namespace gs::plugins

GAINSCHED_EXPORT_CONTROLLER(gs::plugins::GainTableController, "gain_table", "1.0.0",
                            "PID gains scheduled on a setpoint or measurement by table lookup")
