// A plugin built against a different framework ABI: the loader must refuse it before calling
// anything else in it.
#include "gainsched/plugin.hpp"

GAINSCHED_PLUGIN_API const gs::PluginDescriptor* gainsched_plugin_descriptor() {
  static const gs::PluginDescriptor descriptor{999, gs::PluginKind::plant, "bad_abi", "0.0.1",
                                               "built against ABI 999"};
  return &descriptor;
}
