#include "gainsched/config.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <unordered_map>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include "gainsched/engine/experiment/identifier.hpp"
#include "gainsched/engine/io/regular_file.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/testing/allow_only_observer.hpp"

namespace gs {

namespace {
struct Layer {
  YAML::Node node;
  std::shared_ptr<const std::filesystem::path> file;
};
}  // namespace

struct ConfigNode::Impl {
  std::vector<Layer> layers;  // upper first; never empty
  std::string path;
  bool has_null_key = false;  // the value of a key written "~" or left empty, read as "null"
};

namespace {

std::string child_path(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : fmt::format("{}.{}", parent, key);
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map:
      return node.size() == 0 ? "an empty mapping" : "a mapping";
    case YAML::NodeType::Sequence:
      return node.size() == 0 ? "an empty sequence" : "a sequence";
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Scalar:
      return fmt::format("'{}'", node.Scalar());
    default:
      return "an undefined value";
  }
}

/// `text` with bytes that would garble a terminal or a log shown as \xNN.
std::string printable(std::string_view text) {
  std::string shown;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte >= 0x7F)
      shown += fmt::format("\\x{:02x}", byte);
    else
      shown += c;
  }
  return shown;
}

// A mapping key as text. YAML lets any node be a key ("[a, b]: 1", "? {a: 1}"); yaml-cpp's
// as<std::string>() throws its own exception for those, so refuse them here as bad input.
std::string key_text(const YAML::Node& key, const std::filesystem::path& file,
                     const std::string& parent_path) {
  if (key.IsScalar())
    return key.Scalar();
  if (key.IsNull())
    return "null";  // what as<std::string>() makes of "~: 1" or "? : 1"
  const YAML::Mark mark = key.Mark();
  throw ConfigError(fmt::format("{}:{}:{}: {}: expected a name as key, found {}", file.string(),
                                mark.line + 1, mark.column + 1,
                                parent_path.empty() ? "(top level)" : parent_path, describe(key)));
}

ConfigError parse_error(const std::string& source, const YAML::Exception& e) {
  return ConfigError(fmt::format("{}:{}:{}: YAML syntax error: {}", source, e.mark.line + 1,
                                 e.mark.column + 1, e.msg));
}

}  // namespace

ConfigNode::ConfigNode(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
ConfigNode::ConfigNode(const ConfigNode&) = default;
ConfigNode& ConfigNode::operator=(const ConfigNode&) = default;
ConfigNode::ConfigNode(ConfigNode&&) noexcept = default;
ConfigNode& ConfigNode::operator=(ConfigNode&&) noexcept = default;
ConfigNode::~ConfigNode() = default;

namespace {

std::atomic<std::uint64_t> entries_visited{0};

void count_visit() {
  entries_visited.fetch_add(1, std::memory_order_relaxed);
}

/// Reads the text's documents as parser events only, before any node is built: yaml-cpp's
/// LoadAll() loops forever, adding an empty document per turn, on a token that no rule consumes
/// at the start of a document (a ',' first in the file: yaml-cpp issue 1040, in the 0.7 that
/// Debian ships), so the documents are counted here with at most two turns of the parser, and a
/// turn that starts where the previous one did is that token, refused. Tags are refused too:
/// `dt: !!str 0.1` would be read as the number it looks like, and `!custom` means nothing here.
class DocumentScan final : public YAML::EventHandler {
 public:
  DocumentScan(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  /// Throws the ConfigError of the text's first problem, if it has one.
  void scan() {
    std::stringstream in{std::string(text_)};
    YAML::Parser parser(in);
    try {
      if (!parser.HandleNextDocument(*this))
        return;
      throw_first_problem();
      const YAML::Mark first = document_start_;
      if (!parser.HandleNextDocument(*this))
        return;
      const YAML::Mark second = document_start_;
      const std::string_view rest = text_.substr(std::min(text_.size(), std::size_t(second.pos)));
      if (second.pos == first.pos || !rest.starts_with("---")) {
        throw ConfigError(fmt::format(
            "{}:{}:{}: YAML syntax error: unexpected '{}' where a key, a value or the end of the "
            "file was expected (',' separates the entries of a [flow sequence] or a {{flow "
            "mapping}})",
            source_, second.line + 1, second.column + 1, rest.empty() ? ' ' : rest.front()));
      }
      throw ConfigError(fmt::format(
          "{}:{}:{}: (top level): a second YAML document starts here; an experiment file holds "
          "one document (remove the '---' or split the file; `include:` layers files)",
          source_, second.line + 1, second.column + 1));
    } catch (const YAML::Exception& e) {
      throw parse_error(source_, e);
    }
  }

  void OnDocumentStart(const YAML::Mark& mark) override { document_start_ = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& /*mark*/, YAML::anchor_t /*anchor*/) override {}
  void OnAlias(const YAML::Mark& /*mark*/, YAML::anchor_t /*anchor*/) override {}
  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t /*anchor*/,
                const std::string& /*value*/) override {
    check_tag(mark, tag);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t /*anchor*/,
                       YAML::EmitterStyle::value /*style*/) override {
    check_tag(mark, tag);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t /*anchor*/,
                  YAML::EmitterStyle::value /*style*/) override {
    check_tag(mark, tag);
  }
  void OnMapEnd() override {}

 private:
  // yaml-cpp gives '?' to a plain value and '!' to a quoted one: neither is written by the user.
  void check_tag(const YAML::Mark& mark, const std::string& tag) {
    if (tag.empty() || tag == "?" || tag == "!" || first_problem_)
      return;
    constexpr std::string_view core_schema = "tag:yaml.org,2002:";
    const std::string shown =
        tag.starts_with(core_schema) ? "!!" + tag.substr(core_schema.size()) : tag;
    first_problem_ = fmt::format(
        "{}:{}:{}: YAML tag '{}' is not accepted: an experiment file holds plain values, which "
        "gainsched reads by the type each key expects (remove the tag)",
        source_, mark.line + 1, mark.column + 1, shown);
  }
  void throw_first_problem() const {
    if (first_problem_)
      throw ConfigError(*first_problem_);
  }

  std::string_view text_;
  const std::string& source_;
  YAML::Mark document_start_;
  std::optional<std::string> first_problem_;
};

/// The text's one YAML document. yaml-cpp's Load keeps the first document and drops the rest
/// silently, which hides half of a file pasted twice; DocumentScan refuses them first.
YAML::Node parse_document(std::string_view text, const std::string& source) {
  if (text.size() > limits::experiment_file_bytes) {
    throw ConfigError(
        fmt::format("{}: the experiment text is {} bytes, more than the limit of {} bytes "
                    "(limits::experiment_file_bytes)",
                    source, text.size(), limits::experiment_file_bytes));
  }
  DocumentScan(text, source).scan();
  try {
    return YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    throw parse_error(source, e);
  }
}

std::string read_text(const std::filesystem::path& file, const std::string& what) {
  // Refused before reading: parsing holds about 100 bytes per byte of YAML.
  return read_regular_file(file, what, limits::experiment_file_bytes,
                           "limits::experiment_file_bytes", "give the YAML file itself");
}

std::string chain_text(const std::vector<std::filesystem::path>& chain) {
  std::vector<std::string> names;
  for (const auto& file : chain)
    names.push_back(file.string());
  return fmt::format("{}", fmt::join(names, " -> "));
}

}  // namespace

struct ConfigNode::IncludeWalk {
  std::vector<std::filesystem::path> chain;
  std::size_t files_read = 0;
  std::uintmax_t bytes_read = 0;
};

ConfigNode ConfigNode::load_file(const std::filesystem::path& file) {
  IncludeWalk walk;
  return load_included(file, walk);
}

ConfigNode ConfigNode::load_included(const std::filesystem::path& file, IncludeWalk& walk) {
  auto& chain = walk.chain;
  const std::string text = read_text(file, chain.empty() ? "experiment file" : "included file");
  // Counted with repeats: a file that includes the next one twice, twenty times over, would read
  // the last one a million times (an include "billion laughs").
  ++walk.files_read;
  walk.bytes_read += text.size();
  if (walk.bytes_read > limits::included_bytes) {
    throw ConfigError(fmt::format(
        "{}: reading it brings the experiment and its includes to {} bytes, more than the limit "
        "of {} bytes (limits::included_bytes), counting a file included twice twice (include "
        "chain: {})",
        file.string(), walk.bytes_read, limits::included_bytes, chain_text(chain)));
  }
  auto impl = std::make_shared<Impl>();
  impl->layers.push_back(
      {parse_document(text, file.string()), std::make_shared<const std::filesystem::path>(file)});
  ConfigNode node(std::move(impl));
  std::error_code error;
  chain.push_back(std::filesystem::weakly_canonical(file, error));
  if (auto include = node.is_map() ? node.find("include") : std::nullopt) {
    std::vector<ConfigNode> entries;
    if (include->is_sequence()) {
      for (std::size_t i = 0; i < include->size(); ++i)
        entries.push_back(include->at(i));
    } else {
      entries.push_back(*include);
    }
    std::optional<ConfigNode> below;
    for (const auto& entry : entries) {
      const std::filesystem::path included = entry.resolve_path(entry.as_string());
      const auto canonical = std::filesystem::weakly_canonical(included, error);
      if (std::find(chain.begin(), chain.end(), canonical) != chain.end()) {
        auto cycle = chain;
        cycle.push_back(canonical);
        entry.fail(
            fmt::format("including '{}' makes a cycle: {}", entry.as_string(), chain_text(cycle)));
      }
      // Checked before the file is opened: the loader recurses once per level, and a chain of
      // thousands of files would overflow the stack.
      if (chain.size() >= limits::include_depth) {
        entry.fail(
            fmt::format("including '{}' would nest includes {} deep, more than the limit "
                        "of {} (limits::include_depth)",
                        entry.as_string(), chain.size() + 1, limits::include_depth));
      }
      if (walk.files_read >= limits::included_files) {
        entry.fail(fmt::format(
            "including '{}' would read more than {} files (limits::included_files), counting a "
            "file included twice twice: do the includes repeat one another?",
            entry.as_string(), limits::included_files));
      }
      if (!std::filesystem::is_regular_file(included, error)) {
        auto missing = chain;
        missing.push_back(included);
        entry.fail(fmt::format(
            "included file '{}' {} (include chain: {})", included.string(),
            std::filesystem::exists(included, error) ? "is not a regular file" : "does not exist",
            chain_text(missing)));
      }
      ConfigNode layer = load_included(included, walk);
      if (!layer.is_map())
        entry.fail(fmt::format("included file '{}' is not a mapping of experiment sections",
                               included.string()));
      below = below ? layer.layered_over(*below) : layer;
    }
    if (below)
      node = node.layered_over(*below);
  }
  chain.pop_back();
  return node;
}

ConfigNode ConfigNode::parse(std::string_view yaml_text, const std::string& source_name) {
  auto impl = std::make_shared<Impl>();
  impl->layers.push_back({parse_document(yaml_text, source_name),
                          std::make_shared<const std::filesystem::path>(source_name)});
  return ConfigNode(std::move(impl));
}

ConfigNode ConfigNode::layered_over(const ConfigNode& defaults) const {
  auto impl = std::make_shared<Impl>(*impl_);
  if (is_null()) {
    impl->layers = defaults.impl_->layers;
    impl->path = impl_->path;
  } else if (is_map() && defaults.is_map()) {
    for (const auto& layer : defaults.impl_->layers)
      impl->layers.push_back(layer);
  }
  return ConfigNode(std::move(impl));
}

bool ConfigNode::is_map() const {
  return impl_->layers.front().node.IsMap();
}
bool ConfigNode::is_sequence() const {
  return impl_->layers.front().node.IsSequence();
}
bool ConfigNode::is_scalar() const {
  return impl_->layers.front().node.IsScalar();
}
bool ConfigNode::is_null() const {
  return impl_->layers.front().node.IsNull();
}

namespace {

/// The value of `key` in the mapping `map` (the first, if the key appears twice).
std::optional<YAML::Node> child_of(const YAML::Node& map, std::string_view key) {
  for (const auto& entry : map) {
    count_visit();
    const YAML::Node& name = entry.first;
    if (name.IsScalar() ? name.Scalar() == key : name.IsNull() && key == "null")
      return entry.second;
  }
  return std::nullopt;
}

}  // namespace

std::optional<ConfigNode> ConfigNode::find(std::string_view key) const {
  auto impl = std::make_shared<Impl>();
  impl->path = child_path(impl_->path, key);
  for (const auto& layer : impl_->layers) {
    if (!layer.node.IsMap())
      break;
    const auto child = child_of(layer.node, key);
    if (!child)
      continue;
    // A map merges with the maps of lower layers; anything else hides them.
    if (!impl->layers.empty() && !child->IsMap())
      break;
    impl->layers.push_back({*child, layer.file});
    if (!child->IsMap())
      break;
  }
  if (impl->layers.empty())
    return std::nullopt;
  return ConfigNode(std::move(impl));
}

bool ConfigNode::has(std::string_view key) const {
  return find(key).has_value();
}

ConfigNode ConfigNode::at(std::string_view key) const {
  if (!is_map())
    fail_expected(fmt::format("a mapping with key '{}'", key));
  auto child = find(key);
  if (!child && key == "null") {
    // keys() names a key written "~" (or left empty) "null", which no look-up finds.
    fail("a key written ~ (or left empty) has no name: give it one");
  }
  if (!child)
    fail(fmt::format("missing required key '{}'", key));
  return *child;
}

std::vector<std::pair<std::string, ConfigNode>> ConfigNode::entries() const {
  struct Entry {
    std::string name;
    std::shared_ptr<Impl> impl;
    bool closed = false;  // a layer gave a value that hides the lower ones
  };
  std::vector<Entry> found;
  std::unordered_map<std::string, std::size_t> position;
  for (const auto& layer : impl_->layers) {
    if (!layer.node.IsMap())
      break;
    std::unordered_map<std::string, YAML::Mark> in_layer;
    for (const auto& entry : layer.node) {
      count_visit();
      auto name = key_text(entry.first, *layer.file, impl_->path);
      // YAML parsers keep one of two equal keys silently; a hand-edited file deserves better.
      const auto [seen, first] = in_layer.emplace(name, entry.first.Mark());
      if (!first) {
        const YAML::Mark again = entry.first.Mark();
        throw ConfigError(fmt::format("{}:{}:{}: {}: key '{}' appears twice (first at line {})",
                                      layer.file->string(), again.line + 1, again.column + 1,
                                      child_path(impl_->path, name), name, seen->second.line + 1));
      }
      const YAML::Node& value = entry.second;
      const auto [at, inserted] = position.emplace(name, found.size());
      if (inserted) {
        auto impl = std::make_shared<Impl>();
        impl->path = child_path(impl_->path, name);
        impl->layers.push_back({value, layer.file});
        impl->has_null_key = entry.first.IsNull();
        found.push_back({std::move(name), std::move(impl), !value.IsMap()});
        continue;
      }
      // The same merge as find(): maps merge with lower maps, anything else hides them.
      Entry& merged = found[at->second];
      if (merged.closed)
        continue;
      if (!value.IsMap()) {
        merged.closed = true;
        continue;
      }
      merged.impl->layers.push_back({value, layer.file});
    }
  }
  std::vector<std::pair<std::string, ConfigNode>> result;
  result.reserve(found.size());
  for (auto& entry : found)
    result.emplace_back(std::move(entry.name), ConfigNode(std::move(entry.impl)));
  return result;
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> result;
  for (auto& entry : entries())
    result.push_back(std::move(entry.first));
  return result;
}

void ConfigNode::allow_only(std::initializer_list<std::string_view> allowed) const {
  allow_only(std::vector<std::string>(allowed.begin(), allowed.end()));
}

namespace {
std::atomic<testing::AllowOnlyObserver> allow_only_observer{nullptr};
}  // namespace

void testing::observe_allow_only(AllowOnlyObserver observer) {
  allow_only_observer.store(observer);
}

void ConfigNode::allow_only(const std::vector<std::string>& allowed) const {
  if (const testing::AllowOnlyObserver observer = allow_only_observer.load())
    observer(*this, allowed);
  if (is_null())
    return;
  if (!is_map())
    fail_expected("a mapping");
  for (const auto& key : keys()) {
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end())
      continue;
    const std::string nearest = nearest_name(key, allowed);
    const std::string hint = nearest.empty() ? "" : fmt::format("; did you mean '{}'?", nearest);
    const std::string valid = allowed.empty()
                                  ? "no keys are allowed here"
                                  : fmt::format("valid keys: {}", fmt::join(allowed, ", "));
    // Point at the key itself, not at its value.
    for (const auto& layer : impl_->layers) {
      if (!layer.node.IsMap())
        break;
      for (const auto& entry : layer.node) {
        count_visit();
        if (key_text(entry.first, *layer.file, impl_->path) != key)
          continue;
        const YAML::Mark mark = entry.first.Mark();
        throw ConfigError(fmt::format("{}:{}:{}: {}: unknown key '{}'{} ({})", layer.file->string(),
                                      mark.line + 1, mark.column + 1, child_path(impl_->path, key),
                                      key, hint, valid));
      }
    }
  }
}

std::size_t ConfigNode::size() const {
  if (is_null())
    return 0;
  if (!is_sequence())
    fail_expected("a sequence");
  return impl_->layers.front().node.size();
}

ConfigNode ConfigNode::at(std::size_t index) const {
  if (index >= size())
    fail(fmt::format("has no element {}", index));
  auto impl = std::make_shared<Impl>();
  const auto& layer = impl_->layers.front();
  const YAML::Node& sequence = layer.node;
  impl->layers.push_back({sequence[index], layer.file});
  impl->path = fmt::format("{}[{}]", impl_->path, index);
  return ConfigNode(std::move(impl));
}

double ConfigNode::as_double() const {
  if (!is_scalar())
    fail_expected("a number");
  double value = 0.0;
  if (!YAML::convert<double>::decode(impl_->layers.front().node, value)) {
    fail_expected("a number");
  }
  if (!std::isfinite(value))
    fail_expected("a finite number");
  return value;
}

std::int64_t ConfigNode::as_int() const {
  if (!is_scalar())
    fail_expected("an integer");
  std::int64_t value = 0;
  if (!YAML::convert<std::int64_t>::decode(impl_->layers.front().node, value)) {
    fail_expected("an integer");
  }
  return value;
}

std::size_t ConfigNode::as_size() const {
  const std::int64_t value = as_int();
  if (value < 0)
    fail_expected("a non-negative integer");
  return static_cast<std::size_t>(value);
}

std::size_t ConfigNode::as_count(std::size_t limit, std::string_view limit_name) const {
  const std::size_t value = as_size();
  if (value == 0)
    fail_expected("a positive count");
  if (value > limit)
    fail(fmt::format("{} is more than the limit of {} ({})", value, limit, limit_name));
  return value;
}

std::uint64_t ConfigNode::as_uint64() const {
  if (!is_scalar())
    fail_expected("a non-negative integer");
  std::uint64_t value = 0;
  const std::string& text = impl_->layers.front().node.Scalar();
  if (text.empty() || text.front() == '-' ||
      !YAML::convert<std::uint64_t>::decode(impl_->layers.front().node, value)) {
    fail_expected("a non-negative integer");
  }
  return value;
}

bool ConfigNode::as_bool() const {
  if (!is_scalar())
    fail_expected("true or false");
  bool value = false;
  if (!YAML::convert<bool>::decode(impl_->layers.front().node, value)) {
    fail_expected("true or false");
  }
  return value;
}

std::string ConfigNode::as_string() const {
  if (!is_scalar())
    fail_expected("a string");
  return impl_->layers.front().node.Scalar();
}

std::string ConfigNode::as_identifier(std::string_view what) const {
  std::string name = as_string();
  check_identifier(name, what);
  return name;
}

void ConfigNode::check_identifier(const std::string& name, std::string_view what) const {
  if (impl_->has_null_key)
    fail("a key written ~ (or left empty) has no name: give it one");
  if (const std::string problem = identifier_problem(name); !problem.empty()) {
    fail(
        fmt::format("{} '{}' {}: a name that becomes a file or folder name is 1 to {} bytes of "
                    "UTF-8 without '/', '\\', quotes, '..' or control characters, not "
                    "starting with '.' or '-'",
                    what, printable(name), problem, limits::identifier_bytes));
  }
}

std::vector<std::string> ConfigNode::as_distinct_strings() const {
  std::vector<std::string> values = as_strings();
  std::unordered_map<std::string_view, std::size_t> first;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto [seen, inserted] = first.emplace(values[i], i);
    if (!inserted) {
      at(i).fail(
          fmt::format("'{}' is listed twice (first as element {})", values[i], seen->second));
    }
  }
  return values;
}

std::vector<double> ConfigNode::as_doubles() const {
  if (!is_sequence())
    fail_expected("a sequence of numbers");
  std::vector<double> values;
  for (std::size_t i = 0; i < size(); ++i)
    values.push_back(at(i).as_double());
  return values;
}

std::array<double, 2> ConfigNode::as_range() const {
  const auto values = as_doubles();
  if (values.size() != 2)
    fail(fmt::format("expected [low, high], found {} values", values.size()));
  if (!(values[0] < values[1])) {
    fail(fmt::format("expected low < high, found [{}, {}]", values[0], values[1]));
  }
  return {values[0], values[1]};
}

std::vector<std::string> ConfigNode::as_strings() const {
  if (!is_sequence())
    fail_expected("a sequence of names");
  std::vector<std::string> values;
  for (std::size_t i = 0; i < size(); ++i)
    values.push_back(at(i).as_string());
  return values;
}

double ConfigNode::get_double(std::string_view key, double fallback) const {
  auto child = find(key);
  return child ? child->as_double() : fallback;
}
std::size_t ConfigNode::get_size(std::string_view key, std::size_t fallback) const {
  auto child = find(key);
  return child ? child->as_size() : fallback;
}
bool ConfigNode::get_bool(std::string_view key, bool fallback) const {
  auto child = find(key);
  return child ? child->as_bool() : fallback;
}
std::string ConfigNode::get_string(std::string_view key, const std::string& fallback) const {
  auto child = find(key);
  return child ? child->as_string() : fallback;
}

std::string ConfigNode::as_choice(std::initializer_list<std::string_view> choices) const {
  std::vector<std::string> names(choices.begin(), choices.end());
  const std::string value = is_scalar() ? as_string() : std::string();
  if (std::find(names.begin(), names.end(), value) != names.end() && is_scalar())
    return value;
  const std::string nearest = is_scalar() ? nearest_name(value, names) : "";
  fail(fmt::format("expected one of {}, found {}{}", fmt::join(names, ", "),
                   describe(impl_->layers.front().node),
                   nearest.empty() ? "" : fmt::format(" (did you mean '{}'?)", nearest)));
}

std::string ConfigNode::location() const {
  const auto& layer = impl_->layers.front();
  const YAML::Mark mark = layer.node.Mark();
  if (mark.is_null())
    return layer.file->string();
  return fmt::format("{}:{}:{}", layer.file->string(), mark.line + 1, mark.column + 1);
}

const std::string& ConfigNode::path() const {
  return impl_->path;
}

std::filesystem::path ConfigNode::file() const {
  return *impl_->layers.front().file;
}

std::filesystem::path ConfigNode::resolve_path(const std::string& written) const {
  std::filesystem::path p(written);
  if (p.is_absolute())
    return p;
  return file().parent_path() / p;
}

namespace {

/// True when `message` starts "<file>:<line>:<col>: ", as a located ConfigError's message does.
bool located_in(std::string_view message, const std::string& file) {
  if (!message.starts_with(file) || message.size() <= file.size() || message[file.size()] != ':')
    return false;
  std::size_t at = file.size() + 1;
  for (int number = 0; number < 2; ++number) {
    const std::size_t digits = at;
    while (at < message.size() && message[at] >= '0' && message[at] <= '9')
      ++at;
    if (at == digits || at >= message.size() || message[at] != ':')
      return false;
    ++at;
  }
  return message.substr(at).starts_with(" ");
}

}  // namespace

void ConfigNode::fail(const std::string& message) const {
  // A plugin that catches a located refusal and fails again at its node would print the place
  // twice ("o.yaml:7:45: inputs: o.yaml:7:45: inputs: ..."): the inner place is the precise one.
  if (located_in(message, impl_->layers.front().file->string()))
    throw ConfigError(message);
  throw ConfigError(fmt::format("{}: {}: {}", location(),
                                impl_->path.empty() ? "(top level)" : impl_->path, message));
}

void ConfigNode::fail_expected(const std::string& what) const {
  fail(fmt::format("expected {}, found {}", what, describe(impl_->layers.front().node)));
}

std::uint64_t config_entries_visited() {
  return entries_visited.load(std::memory_order_relaxed);
}

std::string nearest_name(std::string_view name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const auto& candidate : candidates) {
    // Levenshtein distance, one row at a time.
    std::vector<std::size_t> row(candidate.size() + 1);
    for (std::size_t j = 0; j <= candidate.size(); ++j)
      row[j] = j;
    for (std::size_t i = 1; i <= name.size(); ++i) {
      std::size_t diagonal = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= candidate.size(); ++j) {
        const std::size_t above = row[j];
        const bool same = std::tolower(static_cast<unsigned char>(name[i - 1])) ==
                          std::tolower(static_cast<unsigned char>(candidate[j - 1]));
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
        diagonal = above;
      }
    }
    // A name that is a prefix of the candidate ("batch" for "batch_size") is a near miss.
    const bool prefix = name.size() >= 3 && candidate.size() > name.size() &&
                        candidate.compare(0, name.size(), name) == 0;
    if (prefix)
      row.back() = std::min<std::size_t>(row.back(), 1);
    if (row.back() < best_distance) {
      best_distance = row.back();
      best = candidate;
    }
  }
  const std::size_t tolerance = std::max<std::size_t>(2, name.size() / 3);
  return best_distance <= tolerance ? best : std::string();
}

}  // namespace gs
