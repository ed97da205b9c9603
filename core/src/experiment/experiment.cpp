// Loading an experiment: the order its sections are read in (build), the plugin folders, the
// integrator and `simulate:` here; the plant, the loop, the scenarios and the controllers each in
// their <section>_section.cpp.

#include "gainsched/engine/experiment/experiment.hpp"

#include <charconv>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "experiment_sections.hpp"
#include "gainsched/engine/analysis/steady_state.hpp"
#include "gainsched/engine/experiment/presets.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/error.hpp"

namespace gs {

namespace detail {

std::string plugin_reference(const ConfigNode& plugin) {
  const std::string written = plugin.as_string();
  const bool is_path = written.find('/') != std::string::npos ||
                       (written.size() > 3 && written.substr(written.size() - 3) == ".so");
  return is_path ? plugin.resolve_path(written).string() : written;
}

ConfigNode empty_settings(const ConfigNode& owner) {
  // ConfigNode makes a node only by parsing, and a text parsed under the owner's location as its
  // file name read "o.yaml:4:34:1:1: (top level): ..." in every refusal. So the text puts its
  // `{}` at the owner's line and column, under the owner's keys and `settings`: a refusal then
  // reads "o.yaml:4:34: controllers.c.estimator.settings: ...", as a `settings: {}` written there
  // would (an owner on the first line whose column the keys take gets a column further right).
  std::vector<std::string> keys;
  const std::string path = owner.path().empty() ? "settings" : owner.path() + ".settings";
  for (std::size_t start = 0;;) {
    const std::size_t dot = path.find('.', start);
    keys.push_back(path.substr(start, dot == std::string::npos ? dot : dot - start));
    if (dot == std::string::npos)
      break;
    start = dot + 1;
  }
  std::string text;
  for (const std::string& key : keys) {
    text += "{'";
    for (const char c : key)
      text += c == '\'' ? std::string("''") : std::string(1, c);
    text += "': ";
  }
  // "file:line:column" (the file may hold colons itself; without a mark, the file alone).
  std::size_t line = 1, column = 1;
  const std::string at = owner.location();
  const std::size_t column_colon = at.rfind(':');
  if (column_colon != std::string::npos && column_colon > 0) {
    const std::size_t line_colon = at.rfind(':', column_colon - 1);
    const char* end = at.data() + at.size();
    std::size_t l = 0, c = 0;
    if (line_colon != std::string::npos &&
        std::from_chars(at.data() + line_colon + 1, at.data() + column_colon, l).ptr ==
            at.data() + column_colon &&
        std::from_chars(at.data() + column_colon + 1, end, c).ptr == end && l > 0 && c > 0) {
      line = l;
      column = c;
    }
  }
  if (line > 1)
    text += std::string(line - 1, '\n') + std::string(column - 1, ' ');
  else if (column - 1 > text.size())
    text += std::string(column - 1 - text.size(), ' ');
  text += "{}" + std::string(keys.size(), '}');
  ConfigNode node = ConfigNode::parse(text, owner.file().string());
  for (const std::string& key : keys)
    node = node[key];
  return node;
}

std::vector<std::pair<std::string, ConfigNode>> named_entries(const ConfigNode& section,
                                                              std::string_view what) {
  const std::string expected = fmt::format("a mapping of named {}", what);
  if (!section.is_map())
    section.fail_expected(expected);
  auto entries = section.entries();
  if (entries.empty())
    section.fail_expected(expected);
  return entries;
}

}  // namespace detail

Experiment::Experiment(ConfigNode document)
    : document_(std::move(document)), loader_(std::make_unique<PluginLoader>()) {}

Experiment::~Experiment() {
  // Controllers and the plant are plugin objects: release them before the loader's bookkeeping.
  prototypes_.clear();
  plant_ = PluginPtr<Plant>();
}

std::unique_ptr<Experiment> Experiment::load(const std::filesystem::path& file) {
  std::unique_ptr<Experiment> experiment(new Experiment(ConfigNode::load_file(file)));
  experiment->build();
  return experiment;
}

std::unique_ptr<Experiment> Experiment::parse(const std::string& yaml_text,
                                              const std::string& source_name) {
  std::unique_ptr<Experiment> experiment(new Experiment(ConfigNode::parse(yaml_text, source_name)));
  experiment->build();
  return experiment;
}

void Experiment::build() {
  if (document_.is_null())
    document_.fail("the experiment file is empty");
  if (!document_.is_map())
    document_.fail_expected("a mapping of experiment sections");
  const std::vector<std::string> sections{
      "name",       "description", "preset",    "plugin_paths", "plant",
      "integrator", "loop",        "scenarios", "controllers",  "controller_defaults",
      "simulate",   "run",         "analysis",  "include"};
  document_.allow_only(sections);
  if (auto preset = document_.find("preset")) {
    preset_ = preset->as_string();
    const ConfigNode defaults = load_preset(preset_, *preset);
    defaults.allow_only(sections);
    if (defaults.has("preset"))
      defaults["preset"].fail("a preset cannot name another preset");
    document_ = document_.layered_over(defaults);
  }
  if (auto name = document_.find("name")) {
    name_ = name->as_identifier("the experiment name");
  } else {
    name_ = document_.file().stem().string();
    document_.check_identifier(name_, "the experiment name (from the file name; set `name:`)");
  }
  if (auto paths = document_.find("plugin_paths")) {
    for (std::size_t i = 0; i < paths->size(); ++i) {
      const ConfigNode entry = paths->at(i);
      const std::filesystem::path directory = entry.resolve_path(entry.as_string());
      if (!std::filesystem::is_directory(directory)) {
        entry.fail(fmt::format("plugin folder '{}' does not exist", directory.string()));
      }
      loader_->add_directory(directory);
    }
  }
  parse_plant();
  integrator_ = document_.has("integrator") ? parse_integrator_settings(document_["integrator"])
                                            : IntegratorSettings{};
  parse_loop();
  check_initial_steady_state();
  parse_scenarios();
  parse_controllers();
  check_constraint_outputs();
  check_measured_observations();
  for (const auto& spec : controllers_)
    check_training(spec);
  parse_simulate();
  // Checked now so that `validate` refuses what `analyze` would; parsing integrates nothing.
  if (auto analysis = document_.find("analysis"))
    parse_analysis(*analysis, *this);
  if (auto run = document_.find("run"))
    parse_study_plan(*run, *this);
}

void Experiment::parse_simulate() {
  simulate_.controller = controllers_.front().name;
  simulate_.scenario = scenarios_.front().name;
  if (auto node = document_.find("simulate")) {
    node->allow_only({"controller", "scenario", "noise", "seed"});
    if (auto c = node->find("controller")) {
      simulate_.controller = c->as_string();
      try {
        controller_spec(simulate_.controller);
      } catch (const ConfigError& e) {
        c->fail(e.what());
      }
    }
    if (auto s = node->find("scenario")) {
      simulate_.scenario = s->as_string();
      try {
        scenario(simulate_.scenario);
      } catch (const ConfigError& e) {
        s->fail(e.what());
      }
    }
    simulate_.noise = node->get_bool("noise", true);
    if (auto seed = node->find("seed"))
      simulate_.seed = seed->as_uint64();
  }
}

}  // namespace gs
