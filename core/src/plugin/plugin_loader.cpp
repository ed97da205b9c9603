// The only file that talks to Boost.DLL: a Boost upgrade touches this file alone.
#include "gainsched/plugin_loader.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"

namespace gs {

namespace fs = std::filesystem;

const char* plugin_kind_name(PluginKind kind) {
  switch (kind) {
    case PluginKind::plant:
      return "plant";
    case PluginKind::controller:
      return "controller";
    case PluginKind::optimizer:
      return "optimizer";
  }
  return "unknown";
}

struct PluginLoader::Library {
  boost::dll::shared_library library;
  PluginInfo info;
};

namespace {

constexpr PluginKind kAllKinds[] = {PluginKind::plant, PluginKind::controller,
                                    PluginKind::optimizer};

std::string file_name_for(PluginKind kind, std::string_view name) {
  return fmt::format("gainsched-{}-{}.so", plugin_kind_name(kind), name);
}

bool looks_like_path(std::string_view name_or_path) {
  return name_or_path.find('/') != std::string_view::npos ||
         (name_or_path.size() > 3 && name_or_path.substr(name_or_path.size() - 3) == ".so");
}

std::string describe_plugin(const PluginInfo& info) {
  return fmt::format("{} plugin '{}' ({})", plugin_kind_name(info.kind), info.name,
                     info.file.string());
}

}  // namespace

PluginLoader::PluginLoader() = default;
PluginLoader::~PluginLoader() = default;

void PluginLoader::add_directory(const fs::path& directory) {
  added_directories_.push_back(directory);
}

std::vector<fs::path> PluginLoader::search_directories() const {
  std::vector<fs::path> directories = added_directories_;
  if (const char* env = std::getenv("GAINSCHED_PLUGIN_PATH")) {
    std::stringstream list(env);
    std::string entry;
    while (std::getline(list, entry, ':')) {
      if (!entry.empty())
        directories.emplace_back(entry);
    }
  }
  // The folder beside libgainsched: the build tree's, or the install prefix's wherever it moved.
  directories.push_back(fs::path(boost::dll::this_line_location().parent_path().string()) /
                        GAINSCHED_PLUGIN_SUBDIR);
  directories.emplace_back(GAINSCHED_INSTALL_PLUGIN_DIR);
  std::vector<fs::path> unique;
  for (const auto& d : directories) {
    const fs::path normal = fs::weakly_canonical(d);
    if (std::find(unique.begin(), unique.end(), normal) == unique.end())
      unique.push_back(normal);
  }
  return unique;
}

std::shared_ptr<PluginLoader::Library> PluginLoader::open_file(const fs::path& file) {
  std::error_code ec;
  const fs::path canonical = fs::canonical(file, ec);
  if (ec)
    throw PluginNotFoundError(fmt::format("plugin file '{}' does not exist", file.string()));
  for (auto it = opened_.begin(); it != opened_.end();) {
    if (auto library = it->second.lock()) {
      if (it->first == canonical)
        return library;
      ++it;
    } else {
      it = opened_.erase(it);
    }
  }
  auto library = std::make_shared<Library>();
  try {
    library->library.load(boost::dll::fs::path(canonical.string()),
                          boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    throw PluginError(
        fmt::format("cannot load '{}' as a plugin: {}", canonical.string(), e.what()));
  }
  if (!library->library.has(kDescriptorSymbol)) {
    throw PluginError(
        fmt::format("'{}' is not a gainsched plugin: it exports no '{}' (end the "
                    "plugin's source with a GAINSCHED_EXPORT_... macro)",
                    canonical.string(), kDescriptorSymbol));
  }
  const PluginDescriptor* descriptor =
      library->library.get<const PluginDescriptor*()>(kDescriptorSymbol)();
  if (descriptor == nullptr) {
    throw PluginError(fmt::format("'{}' returned no plugin descriptor", canonical.string()));
  }
  // The ABI version is the descriptor's first field, so it can be read whatever the version.
  if (descriptor->abi_version != kAbiVersion) {
    throw PluginAbiError(fmt::format(
        "'{}' was built against gainsched ABI version {}, but this gainsched ({}) has ABI "
        "version {}: rebuild the plugin against this version",
        canonical.string(), descriptor->abi_version, kVersion, kAbiVersion));
  }
  library->info.abi_version = descriptor->abi_version;
  library->info.kind = descriptor->kind;
  library->info.name = descriptor->name ? descriptor->name : "";
  library->info.version = descriptor->version ? descriptor->version : "";
  library->info.summary = descriptor->summary ? descriptor->summary : "";
  library->info.file = canonical;
  if (std::find(std::begin(kAllKinds), std::end(kAllKinds), library->info.kind) ==
      std::end(kAllKinds)) {
    throw PluginError(fmt::format("'{}' declares an unknown plugin kind {}", canonical.string(),
                                  static_cast<std::uint32_t>(library->info.kind)));
  }
  opened_.emplace_back(canonical, library);
  return library;
}

std::shared_ptr<PluginLoader::Library> PluginLoader::open(PluginKind kind,
                                                          std::string_view name_or_path) {
  std::shared_ptr<Library> library;
  if (looks_like_path(name_or_path)) {
    library = open_file(fs::path(name_or_path));
  } else {
    const auto directories = search_directories();
    for (const auto& directory : directories) {
      const fs::path candidate = directory / file_name_for(kind, name_or_path);
      if (fs::exists(candidate)) {
        library = open_file(candidate);
        break;
      }
    }
    if (!library) {
      // A plugin of that name but another kind is a more useful message than "not found".
      for (PluginKind other : kAllKinds) {
        for (const auto& directory : directories) {
          const fs::path candidate = directory / file_name_for(other, name_or_path);
          if (other != kind && fs::exists(candidate)) {
            throw PluginKindError(fmt::format("'{}' is a {} plugin ({}), not a {} plugin",
                                              name_or_path, plugin_kind_name(other),
                                              candidate.string(), plugin_kind_name(kind)));
          }
        }
      }
      std::vector<std::string> available;
      for (const auto& info : discover()) {
        if (info.kind == kind)
          available.push_back(info.name);
      }
      std::vector<std::string> searched;
      for (const auto& d : directories)
        searched.push_back(d.string());
      const std::string nearest = nearest_name(name_or_path, available);
      throw PluginNotFoundError(fmt::format(
          "no {} plugin named '{}'{} (looked for {} in: {}; {} plugins found: {}; set "
          "GAINSCHED_PLUGIN_PATH or the experiment's plugin_paths to search elsewhere)",
          plugin_kind_name(kind), name_or_path,
          nearest.empty() ? "" : fmt::format("; did you mean '{}'?", nearest),
          file_name_for(kind, name_or_path), fmt::join(searched, ", "), plugin_kind_name(kind),
          available.empty() ? "none" : fmt::format("{}", fmt::join(available, ", "))));
    }
    if (library->info.name != name_or_path) {
      throw PluginError(
          fmt::format("'{}' calls itself '{}', not '{}': rename the file or fix the "
                      "name in its export macro",
                      library->info.file.string(), library->info.name, name_or_path));
    }
  }
  if (library->info.kind != kind) {
    throw PluginKindError(fmt::format("{} is not a {} plugin", describe_plugin(library->info),
                                      plugin_kind_name(kind)));
  }
  return library;
}

PluginInfo PluginLoader::find(PluginKind kind, std::string_view name_or_path) {
  return open(kind, name_or_path)->info;
}

std::vector<PluginInfo> PluginLoader::discover() {
  std::vector<PluginInfo> found;
  for (const auto& directory : search_directories()) {
    std::error_code ec;
    if (!fs::is_directory(directory, ec))
      continue;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(directory, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("gainsched-", 0) == 0 && entry.path().extension() == ".so") {
        files.push_back(entry.path());
      }
    }
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      try {
        found.push_back(open_file(file)->info);
      } catch (const PluginError&) {
        // Not a loadable plugin (or a stale build): listing goes on without it.
      }
    }
  }
  std::stable_sort(found.begin(), found.end(), [](const PluginInfo& a, const PluginInfo& b) {
    return std::tie(a.kind, a.name) < std::tie(b.kind, b.name);
  });
  return found;
}

namespace {

template <class Base, class Args, class Library>
PluginPtr<Base> create_from(const std::shared_ptr<Library>& library, const Args& args) {
  using Factory = std::unique_ptr<Base>(const Args&);
  const PluginInfo& info = library->info;
  if (!library->library.has(kFactorySymbol)) {
    throw PluginError(
        fmt::format("{} exports no factory '{}'", describe_plugin(info), kFactorySymbol));
  }
  auto& factory = library->library.template get<Factory>(kFactorySymbol);
  std::unique_ptr<Base> object;
  try {
    object = factory(args);
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{} (reported by {} plugin '{}')", e.what(),
                                  plugin_kind_name(info.kind), info.name));
  } catch (const std::exception& e) {
    throw PluginFailure(fmt::format("{}: its factory threw: {}", describe_plugin(info), e.what()));
  } catch (...) {
    throw PluginFailure(
        fmt::format("{}: its factory threw a non-standard exception", describe_plugin(info)));
  }
  if (!object)
    throw PluginFailure(fmt::format("{}: its factory returned nothing", describe_plugin(info)));
  return PluginPtr<Base>(std::shared_ptr<const void>(library), std::move(object), info.name);
}

}  // namespace

PluginPtr<Plant> PluginLoader::create_plant(std::string_view name_or_path, const PlantArgs& args) {
  const auto library = open(PluginKind::plant, name_or_path);
  auto plant = create_from<Plant>(library, args);
  // Checked once here so that every header, plot and summary can print the unit as it is.
  if (!is_time_unit(plant->time_unit())) {
    throw PluginFailure(fmt::format("{}: time_unit() is '{}', expected one of {}",
                                    describe_plugin(library->info), plant->time_unit(),
                                    fmt::join(kTimeUnits, ", ")));
  }
  return plant;
}

PluginPtr<Controller> PluginLoader::create_controller(std::string_view name_or_path,
                                                      const ControllerArgs& args) {
  return create_from<Controller>(open(PluginKind::controller, name_or_path), args);
}

PluginPtr<Optimizer> PluginLoader::create_optimizer(std::string_view name_or_path,
                                                    const OptimizerArgs& args) {
  return create_from<Optimizer>(open(PluginKind::optimizer, name_or_path), args);
}

PluginPtr<Controller> clone_controller(const PluginPtr<Controller>& controller) {
  try {
    auto copy = controller->clone();
    if (!copy)
      throw Error("clone() returned nothing");
    return controller.adopt(std::move(copy));
  } catch (const std::exception& e) {
    throw PluginFailure(fmt::format("controller plugin '{}': clone failed: {}",
                                    controller.plugin_name(), e.what()));
  }
}

}  // namespace gs
