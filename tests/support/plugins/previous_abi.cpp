// A plant plugin as built before plants could give df/du (ABI 3, the last ABI without
// Plant::has_input_jacobian() and Plant::input_jacobian()): its vtable has no such slots, so the
// loader must refuse it by its ABI version before calling anything in it.
#include "gainsched/plugin.hpp"

GAINSCHED_PLUGIN_API const gs::PluginDescriptor* gainsched_plugin_descriptor() {
  static_assert(gs::kAbiVersion == 7, "the ABI moved on: this plugin stands for ABI 3");
  static const gs::PluginDescriptor descriptor{3, gs::PluginKind::plant, "previous_abi", "0.0.1",
                                               "built against ABI 3, before input_jacobian()"};
  return &descriptor;
}
