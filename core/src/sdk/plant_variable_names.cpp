#include "plant_variable_names.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace gs::detail {

std::size_t index_in(const std::vector<std::string>& names, const std::string& name,
                     const ConfigNode& where, const std::string& what) {
  auto it = std::find(names.begin(), names.end(), name);
  if (it != names.end())
    return static_cast<std::size_t>(it - names.begin());
  const std::string nearest = nearest_name(name, names);
  where.fail(fmt::format("the plant has no {} named '{}'{} ({}s: {})", what, name,
                         nearest.empty() ? "" : fmt::format("; did you mean '{}'?", nearest), what,
                         names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "))));
}

void read_named_values(const ConfigNode& node, const std::vector<std::string>& names,
                       const std::string& what, std::vector<double>& values) {
  if (node.is_null())
    return;
  if (!node.is_map())
    node.fail_expected(fmt::format("a mapping from {} names to numbers", what));
  for (const auto& [key, entry] : node.entries())
    values[index_in(names, key, entry, what)] = entry.as_double();
}

}  // namespace gs::detail
