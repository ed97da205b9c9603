#include "gainsched/engine/experiment/presets.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/config.hpp"

namespace gs {

namespace {

// Presets are YAML documents compiled into the library (core/presets/*.yaml), so an installed CLI
// needs no data files.
struct BuiltinPreset {
  const char* name;
  const char* yaml;
};

constexpr BuiltinPreset kBuiltinPresets[] = {
#include "embedded_presets.inc"
};

}  // namespace

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  for (const auto& preset : kBuiltinPresets)
    names.emplace_back(preset.name);
  return names;
}

ConfigNode load_preset(const std::string& name, const ConfigNode& where) {
  for (const auto& preset : kBuiltinPresets) {
    if (name == preset.name) {
      return ConfigNode::parse(
          preset.yaml, fmt::format("preset '{}' (core/presets/{}.yaml)", preset.name, preset.name));
    }
  }
  const auto names = preset_names();
  const std::string nearest = nearest_name(name, names);
  where.fail(fmt::format("no preset named '{}'{} (presets: {})", name,
                         nearest.empty() ? "" : fmt::format("; did you mean '{}'?", nearest),
                         fmt::join(names, ", ")));
}

}  // namespace gs
