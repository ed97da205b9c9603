#include "gainsched/engine/training/fingerprint.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"
#include "gainsched/version.hpp"

namespace gs {

namespace {

// A scalar's text as a number when the whole of it is one (YAML's plain numbers), else null.
nlohmann::json as_number(const std::string& text) {
  if (text.empty() || text.find_first_not_of("+-0123456789.eE") != std::string::npos)
    return nullptr;
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const long long whole = std::strtoll(begin, &end, 10);
  if (errno == 0 && *end == '\0')
    return whole;
  errno = 0;
  const double value = std::strtod(begin, &end);
  if (errno != 0 || *end != '\0' || !std::isfinite(value))
    return nullptr;
  return value;
}

std::string shown(const nlohmann::json& value) {
  std::string text = value.dump();
  if (text.size() > 80)
    text = text.substr(0, 77) + "...";
  return text;
}

void differ(const nlohmann::json& now, const nlohmann::json& before, const std::string& path,
            std::vector<std::string>& found) {
  if (now == before)
    return;
  const auto below = [&](const std::string& part) {
    return path.empty() ? part : path + "." + part;
  };
  if (now.is_object() && before.is_object()) {
    std::set<std::string> keys;
    for (const auto& [key, value] : now.items())
      keys.insert(key);
    for (const auto& [key, value] : before.items())
      keys.insert(key);
    for (const auto& key : keys) {
      if (!now.contains(key))
        found.push_back(fmt::format("{} removed (was {})", below(key), shown(before[key])));
      else if (!before.contains(key))
        found.push_back(fmt::format("{} {} (absent before)", below(key), shown(now[key])));
      else
        differ(now[key], before[key], below(key), found);
    }
    return;
  }
  if (now.is_array() && before.is_array() && now.size() == before.size()) {
    for (std::size_t i = 0; i < now.size(); ++i)
      differ(now[i], before[i], fmt::format("{}[{}]", path, i), found);
    return;
  }
  found.push_back(fmt::format("{} {} (was {})", path.empty() ? "(the whole)" : path, shown(now),
                              shown(before)));
}

}  // namespace

nlohmann::json canonical_json(const ConfigNode& node) {
  if (node.is_map()) {
    nlohmann::json object = nlohmann::json::object();  // a std::map: keys sorted
    for (const auto& key : node.keys())
      object[key] = canonical_json(node.at(key));
    return object;
  }
  if (node.is_sequence()) {
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t i = 0; i < node.size(); ++i)
      list.push_back(canonical_json(node.at(i)));
    return list;
  }
  if (node.is_null())
    return nullptr;
  const std::string text = node.as_string();
  nlohmann::json number = as_number(text);
  return number.is_null() ? nlohmann::json(text) : number;
}

nlohmann::json experiment_fingerprint(const Experiment& experiment, const std::string& controller) {
  nlohmann::json document = canonical_json(experiment.document());
  nlohmann::json plugins = nlohmann::json::object();
  PluginLoader& loader = experiment.loader();
  const auto add = [&](PluginKind kind, const std::string& name) {
    const PluginInfo info = loader.find(kind, name);
    plugins[fmt::format("{} {}", plugin_kind_name(kind), info.name)] = info.version;
  };
  add(PluginKind::plant, experiment.plant_plugin());
  for (const auto& spec : experiment.controllers()) {
    if (!controller.empty() && spec.name != controller)
      continue;
    add(PluginKind::controller, spec.plugin);
    if (spec.training)
      add(PluginKind::optimizer, experiment.training(spec.name, "").optimizer);
  }
  if (!controller.empty()) {
    for (const char* section : {"run", "simulate", "analysis"})
      document.erase(section);
    if (document.contains("controllers") && document["controllers"].is_object()) {
      nlohmann::json kept = nlohmann::json::object();
      if (document["controllers"].contains(controller))
        kept[controller] = document["controllers"][controller];
      document["controllers"] = std::move(kept);
    }
  }
  return {{"gainsched", kVersion}, {"plugins", plugins}, {"experiment", std::move(document)}};
}

std::vector<std::string> fingerprint_differences(const nlohmann::json& now,
                                                 const nlohmann::json& recorded) {
  std::vector<std::string> found;
  const auto part = [](const nlohmann::json& fingerprint, const char* key) {
    return fingerprint.is_object() && fingerprint.contains(key) ? fingerprint[key]
                                                                : nlohmann::json();
  };
  if (part(now, "gainsched") != part(recorded, "gainsched")) {
    found.push_back(fmt::format("gainsched {} (was {})", shown(part(now, "gainsched")),
                                shown(part(recorded, "gainsched"))));
  }
  const nlohmann::json plugins_now = part(now, "plugins");
  const nlohmann::json plugins_before = part(recorded, "plugins");
  std::set<std::string> plugins;
  for (const auto* side : {&plugins_now, &plugins_before}) {
    if (side->is_object()) {
      for (const auto& [key, value] : side->items())
        plugins.insert(key);
    }
  }
  for (const auto& plugin : plugins) {
    const auto version = [&](const nlohmann::json& side) {
      return side.is_object() && side.contains(plugin) ? side[plugin].get<std::string>()
                                                       : std::string("none");
    };
    if (version(plugins_now) != version(plugins_before)) {
      found.push_back(fmt::format("plugin {} {} (was {})", plugin, version(plugins_now),
                                  version(plugins_before)));
    }
  }
  differ(part(now, "experiment"), part(recorded, "experiment"), "", found);
  return found;
}

void require_same_fingerprint(const nlohmann::json& now, const nlohmann::json& recorded,
                              const std::string& what, const std::string& advice) {
  if (recorded.is_null()) {
    throw ConfigError(
        fmt::format("{} has no fingerprint of its experiment (an older gainsched "
                    "wrote it), so it cannot be checked; {}",
                    what, advice));
  }
  const std::vector<std::string> differences = fingerprint_differences(now, recorded);
  if (differences.empty())
    return;
  constexpr std::size_t kShown = 12;
  std::string list = fmt::format(
      "{}", fmt::join(differences.begin(),
                      differences.begin() +
                          static_cast<std::ptrdiff_t>(std::min(differences.size(), kShown)),
                      "; "));
  if (differences.size() > kShown)
    list += fmt::format("; and {} more", differences.size() - kShown);
  throw ConfigError(fmt::format("{} was made for another experiment: {}; {}", what, list, advice));
}

}  // namespace gs
