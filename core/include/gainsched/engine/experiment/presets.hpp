#pragma once
// Presets: named YAML documents an experiment file is layered over (`preset: paper`). A preset
// supplies defaults; every key the experiment file sets wins.

#include <string>
#include <vector>

namespace gs {

class ConfigNode;

/// Names of the built-in presets.
std::vector<std::string> preset_names();
/// The preset `name` as a ConfigNode; ConfigError at `where` when there is no such preset.
ConfigNode load_preset(const std::string& name, const ConfigNode& where);

}  // namespace gs
