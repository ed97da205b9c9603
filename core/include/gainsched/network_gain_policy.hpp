#pragma once
// What a controller whose PID gains come from a policy network (cirl) shows of its output
// mapping, so that the engine can fit the network to another controller's gains (behavioural
// cloning, gainsched/engine/training/behaviour_cloning.hpp) without knowing the plugin:
//
//   features = features().compute(observation)
//   a = clamp(network()(features), -1, 1)
//   gain_i = from_unit_interval(a_i, gain_low()[i], gain_high()[i])
//
// with the gains named gain_names() (kp_<measured>, tau_i_<measured>, tau_d_<measured>, loop by
// loop: the names of the controller's signals, and of every PID-gains controller's). The
// network's flat parameters are the controller's parameter vector. A controller implements it
// next to Controller; the engine finds it with a dynamic_cast, so its key function (the
// destructor) lives in libgainsched.

#include <span>
#include <string>
#include <vector>

#include "gainsched/network.hpp"
#include "gainsched/observation_features.hpp"

namespace gs {

class NetworkGainPolicy {
 public:
  virtual ~NetworkGainPolicy();

  virtual const ObservationFeatures& features() const = 0;
  /// The network as configured (its parameters are the controller's current ones).
  virtual const Mlp& network() const = 0;
  virtual std::vector<std::string> gain_names() const = 0;
  virtual std::span<const double> gain_low() const = 0;
  virtual std::span<const double> gain_high() const = 0;

 protected:
  NetworkGainPolicy() = default;
  NetworkGainPolicy(const NetworkGainPolicy&) = default;
  NetworkGainPolicy& operator=(const NetworkGainPolicy&) = default;
};

}  // namespace gs
