#pragma once
// Plant variables named in an experiment file: the one place that turns a name into its index
// (refusing an unknown one with the valid names and the nearest) and reads {name: number}
// mappings, for the experiment's sections and the analysis settings alike. Internal to the core.

#include <cstddef>
#include <string>
#include <vector>

#include "gainsched/config.hpp"

namespace gs::detail {

/// The `name` of each of `infos` (a plant's StateInfo, InputInfo, ... list), in order.
template <class Info>
std::vector<std::string> names_of(const std::vector<Info>& infos) {
  std::vector<std::string> names;
  names.reserve(infos.size());
  for (const auto& info : infos)
    names.push_back(info.name);
  return names;
}

/// Index of `name` among `names`, or a ConfigError at `where` naming the valid ones (`what`: the
/// kind of variable, "state", "input", ...) and the nearest.
std::size_t index_in(const std::vector<std::string>& names, const std::string& name,
                     const ConfigNode& where, const std::string& what);

/// Reads a mapping {name: number} into `values` (indexed like `names`); names not given keep
/// their value, a null node changes nothing.
void read_named_values(const ConfigNode& node, const std::vector<std::string>& names,
                       const std::string& what, std::vector<double>& values);

}  // namespace gs::detail
