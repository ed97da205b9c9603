// A plant plugin as built before plants declared their time unit (ABI 2, the last ABI without
// Plant::time_unit()): its vtable has no such slot, so the loader must refuse it by its ABI
// version before calling anything in it.
#include "gainsched/plugin.hpp"

GAINSCHED_PLUGIN_API const gs::PluginDescriptor* gainsched_plugin_descriptor() {
  static_assert(gs::kAbiVersion == 3, "the ABI moved on: this plugin stands for ABI 2");
  static const gs::PluginDescriptor descriptor{2, gs::PluginKind::plant, "previous_abi", "0.0.1",
                                               "built against ABI 2, before time_unit()"};
  return &descriptor;
}
