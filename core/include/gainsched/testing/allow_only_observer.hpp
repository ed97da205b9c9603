#pragma once
// A hook on ConfigNode::allow_only, for tools that list the keys the loaders accept.
//
// The docs test records every allow_only() call (the node's key path and its allowed keys) while
// it loads experiments (tests/docs/settings_keys.cpp), and compares them with the settings tables
// of the docs: the allow_only() calls stay the one list of valid keys.

#include <string>
#include <vector>

#include "gainsched/config.hpp"

namespace gs::testing {

using AllowOnlyObserver = void (*)(const ConfigNode& node, const std::vector<std::string>& allowed);

/// Called by every ConfigNode::allow_only() from now on, before it checks the keys, on whatever
/// thread loads; nullptr (the default) stops observing.
void observe_allow_only(AllowOnlyObserver observer);

}  // namespace gs::testing
