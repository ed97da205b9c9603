#pragma once
// A plant is a continuous-time model dx/dt = f(t, x, u, d; p).
//
// A concrete plant declares, in its constructor, its states, inputs, disturbances and parameters
// (each with a name and a unit), then implements the physics in one const method. The plant holds
// no simulation state: the state vector, the held inputs and the parameter values all belong to
// the caller, so one plant object can drive any number of episodes on any number of threads.

#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace gs {

/// A state of the plant.
struct StateInfo {
  std::string name;
  std::string unit;
  std::string description;
  double initial = 0.0;                                     ///< default initial value
  double lower = -std::numeric_limits<double>::infinity();  ///< physical range
  double upper = std::numeric_limits<double>::infinity();
};

/// A manipulated input; controllers' outputs are clamped to [lower, upper].
struct InputInfo {
  std::string name;
  std::string unit;
  std::string description;
  double lower = 0.0;
  double upper = 0.0;
  double nominal =
      0.0;  ///< the input applied before the first step unless a scenario says otherwise
};

/// An exogenous input that no controller manipulates (a feed concentration, an inlet temperature).
struct DisturbanceInfo {
  std::string name;
  std::string unit;
  std::string description;
  double nominal = 0.0;
};

/// A model constant, overridable from an experiment file.
struct ParameterInfo {
  std::string name;
  std::string unit;
  std::string description;
  double default_value = 0.0;
  /// The physical range a value must lie in (a rate constant, a volume or an area is positive):
  /// experiment files setting or sampling a value outside it are refused (docs/uncertainty.md).
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
};

/// The values held constant while a plant is integrated over one control interval.
struct PlantInputs {
  std::span<const double> inputs;        ///< u, one per InputInfo
  std::span<const double> disturbances;  ///< d, one per DisturbanceInfo
  std::span<const double> parameters;    ///< p, one per ParameterInfo
};

/// The time units a plant may declare (Plant::time_unit()), shortest first.
inline constexpr std::string_view kTimeUnits[] = {"ms", "s", "min", "h", "d"};

/// True if `unit` is one of kTimeUnits.
bool is_time_unit(std::string_view unit);

class Plant {
 public:
  virtual ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  /// Writes dx/dt at (t, x) into dxdt. Must not throw for finite arguments and must not allocate:
  /// it runs inside the integrators' right-hand side.
  virtual void derivatives(double t, std::span<const double> x, const PlantInputs& held,
                           std::span<double> dxdt) const = 0;

  /// The unit of t, of the control interval dt and of every rate of the model: one of
  /// kTimeUnits ("ms", "s", "min", "h", "d"). Trajectory headers ("time [min]"), plots and
  /// summaries print it; the conformance kit and the plugin loader refuse any other value.
  virtual std::string_view time_unit() const = 0;

  /// True if jacobian() is implemented.
  virtual bool has_jacobian() const;
  /// Writes df/dx (state_count() x state_count(), column-major) at (t, x). The default throws.
  virtual void jacobian(double t, std::span<const double> x, const PlantInputs& held,
                        std::span<double> dfdx_column_major) const;

  /// True if input_jacobian() is implemented.
  virtual bool has_input_jacobian() const;
  /// Writes df/du (state_count() x input_count(), column-major) at (t, x) with the held inputs.
  /// Same contract as jacobian(): no allocation, no throw for finite arguments. The default
  /// throws. gs::input_jacobian() (plant_derivatives.hpp) falls back to differences without it.
  virtual void input_jacobian(double t, std::span<const double> x, const PlantInputs& held,
                              std::span<double> dfdu_column_major) const;

  const std::vector<StateInfo>& states() const { return states_; }
  const std::vector<InputInfo>& inputs() const { return inputs_; }
  const std::vector<DisturbanceInfo>& disturbances() const { return disturbances_; }
  const std::vector<ParameterInfo>& parameters() const { return parameters_; }
  std::size_t state_count() const { return states_.size(); }
  std::size_t input_count() const { return inputs_.size(); }
  std::size_t disturbance_count() const { return disturbances_.size(); }
  std::size_t parameter_count() const { return parameters_.size(); }

  /// Index of the named variable; throws ConfigError listing the valid names when there is none.
  std::size_t state_index(std::string_view name) const;
  std::size_t input_index(std::string_view name) const;
  std::size_t disturbance_index(std::string_view name) const;
  std::size_t parameter_index(std::string_view name) const;

  std::vector<double> default_initial_state() const;
  std::vector<double> nominal_inputs() const;
  std::vector<double> nominal_disturbances() const;
  std::vector<double> default_parameters() const;

 protected:
  Plant();
  // Each returns the index of the declared variable, in declaration order.
  std::size_t declare_state(StateInfo info);
  std::size_t declare_input(InputInfo info);
  std::size_t declare_disturbance(DisturbanceInfo info);
  std::size_t declare_parameter(ParameterInfo info);
  /// Declares `infos` in order, as many declare_parameter() calls would, but checks the names in
  /// linear time (a plant with tens of thousands of parameters, such as a tool-exported FMU).
  void declare_parameters(std::vector<ParameterInfo> infos);

 private:
  std::vector<StateInfo> states_;
  std::vector<InputInfo> inputs_;
  std::vector<DisturbanceInfo> disturbances_;
  std::vector<ParameterInfo> parameters_;
};

}  // namespace gs
