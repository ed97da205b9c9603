#pragma once
// Optional settings with a range: what a plugin's constructor reads from its `settings:` section
// when a key may be left out (its default) and a given value must lie in a range. Each refusal
// is located at the value (ConfigNode::fail_expected), as every setting's is.

#include <cstddef>
#include <string_view>

#include "gainsched/config.hpp"

namespace gs {

/// settings[key] as a count from 1 to `limit` (refused naming `limit_name`, e.g.
/// "limits::optimizer_population"), or `fallback` when the key is absent.
inline std::size_t count_setting(const ConfigNode& settings, std::string_view key,
                                 std::size_t fallback, std::size_t limit,
                                 std::string_view limit_name) {
  const auto node = settings.find(key);
  return node ? node->as_count(limit, limit_name) : fallback;
}

/// settings[key] as a number in [low, high] (refused as "expected <expected>, found ..."), or
/// `fallback` when the key is absent. NaN is outside every range.
inline double number_setting(const ConfigNode& settings, std::string_view key, double fallback,
                             double low, double high, const char* expected) {
  const auto node = settings.find(key);
  if (!node)
    return fallback;
  const double value = node->as_double();
  if (!(value >= low && value <= high))
    node->fail_expected(expected);
  return value;
}

/// settings[key] as a number in (0, high] (refused as "expected <expected>, found ..."), or
/// `fallback` when the key is absent: a step, a speed or a fraction that cannot be zero.
inline double positive_setting(const ConfigNode& settings, std::string_view key, double fallback,
                               double high, const char* expected) {
  const auto node = settings.find(key);
  if (!node)
    return fallback;
  const double value = node->as_double();
  if (!(value > 0.0 && value <= high))
    node->fail_expected(expected);
  return value;
}

}  // namespace gs
