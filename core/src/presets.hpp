#pragma once
// Experiment presets compiled into the library (core/presets/*.yaml, see cmake/EmbedPresets.cmake).

#include <string>
#include <vector>

namespace gs::detail {

struct BuiltinPreset {
  const char* name;
  const char* yaml;
};

const std::vector<BuiltinPreset>& builtin_presets();

}  // namespace gs::detail
