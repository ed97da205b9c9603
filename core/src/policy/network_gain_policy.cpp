#include "gainsched/network_gain_policy.hpp"

namespace gs {

// The key function: the type's RTTI lives here, so a plugin's controller and the engine agree on
// it and the engine's dynamic_cast finds the interface.
NetworkGainPolicy::~NetworkGainPolicy() = default;

}  // namespace gs
