#pragma once
// The PID layer's settings as an experiment file writes them, read the same way by every
// controller that ends in a PID layer (pid, cirl, gain_table, and a user's own): the options
// (`form`, `derivative_sign`, `tau_i_offset`) and the `loops:` list with each loop's gain bounds.

#include <array>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "gainsched/config.hpp"
#include "gainsched/controller.hpp"
#include "gainsched/pid_law.hpp"

namespace gs {

inline constexpr std::array<const char*, 3> kPidGainNames{"kp", "tau_i", "tau_d"};

/// [low, high] of kp, tau_i and tau_d where a loop gives none and its gains are physical: wide,
/// but finite so that an optimizer has a box to search.
inline constexpr std::array<std::array<double, 2>, 3> kDefaultPidGainBounds{
    {{-100.0, 100.0}, {0.01, 1000.0}, {0.0, 100.0}}};

/// `form`, `derivative_sign` and `tau_i_offset` of a controller's settings; absent keys keep
/// PidOptions' defaults.
PidOptions read_pid_options(const ConfigNode& settings);

/// What a loop's `bounds:` must give.
enum class PidBoundsRule {
  /// A gain without bounds takes kDefaultPidGainBounds.
  optional,
  /// Every gain needs bounds, because the parameters are normalised onto them.
  normalised,
  /// `bounds:` and each of its gains are required keys, because actions are mapped onto them.
  required,
};

/// One entry of `loops:`.
struct PidLoopSettings {
  PidLoop loop;
  std::string measured;  ///< the controlled variable's name
  ConfigNode node;       ///< the loop's node, for the controller's own keys (gains, tables)
  std::array<std::array<double, 2>, 3> bounds{};  ///< [low, high] of kp, tau_i, tau_d
};

/// Reads `loops:`, a non-empty sequence of maps with `measured` (a controlled variable of the
/// loop), `input` (a plant input no other loop manipulates), `bounds` (per `rule`) and the
/// controller's `extra_keys`. ConfigError, naming the key, for anything else, for low >= high,
/// and for tau_i bounds that let tau_i + tau_i_offset reach zero.
std::vector<PidLoopSettings> read_pid_loops(const ConfigNode& loops, const ControllerArgs& args,
                                            const PidOptions& options, PidBoundsRule rule,
                                            std::initializer_list<std::string_view> extra_keys);

/// The plant's input bounds, in the form PidLayer's constructor takes them.
struct InputBounds {
  std::vector<double> lower;
  std::vector<double> upper;
};
InputBounds input_bounds(const Plant& plant);

}  // namespace gs
