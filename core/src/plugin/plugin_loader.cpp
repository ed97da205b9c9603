// The only file that talks to Boost.DLL: a Boost upgrade touches this file alone.
#include "gainsched/plugin_loader.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include "elf_check.hpp"
#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/shared_library.hpp"
#include "plugin_probe.hpp"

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
    case PluginKind::estimator:
      return "estimator";
  }
  return "unknown";
}

struct PluginLoader::Library {
  boost::dll::shared_library library;
  PluginInfo info;
  std::unique_ptr<PluginSite> site;  // once the descriptor is read
  const void* base = nullptr;        // where the library is mapped, for plugin_site_of
};

namespace {

constexpr PluginKind kAllKinds[] = {PluginKind::plant, PluginKind::controller,
                                    PluginKind::optimizer, PluginKind::estimator};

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

// Every library opened by any loader and still loaded, so that an object can be traced back to
// its plugin (plugin_site_of).
struct OpenedLibrary {
  std::weak_ptr<const void> handle;
  const void* base = nullptr;
  const PluginSite* site = nullptr;
};
std::mutex g_libraries_mutex;
std::vector<OpenedLibrary> g_libraries;

// Throws unless `info`, read from the descriptor of `file`, is of this ABI and a known kind.
void check_descriptor(const PluginInfo& info, const fs::path& file) {
  // The ABI version is the descriptor's first field, so it can be read whatever the version.
  if (info.abi_version != kAbiVersion) {
    throw PluginAbiError(fmt::format(
        "'{}' was built against gainsched ABI version {}, but this gainsched ({}) has ABI "
        "version {}: rebuild the plugin against this version",
        file.string(), info.abi_version, kVersion, kAbiVersion));
  }
  if (std::find(std::begin(kAllKinds), std::end(kAllKinds), info.kind) == std::end(kAllKinds)) {
    throw PluginError(fmt::format("'{}' declares an unknown plugin kind {}", file.string(),
                                  static_cast<std::uint32_t>(info.kind)));
  }
}

void check_elf(const fs::path& file) {
  const std::string problem = detail::elf_problem(file);
  if (!problem.empty())
    throw PluginError(fmt::format("'{}' is not a usable plugin file: {}", file.string(), problem));
}

// A static initialiser that throws ends the process inside dlopen(); this names the file first
// (the crash report then adds where the engine was). Set only around the in-process dlopen().
std::string g_loading_file;
[[noreturn]] void report_throwing_static_initialiser() {
  const std::string message = fmt::format(
      "error: plugin file '{}': a static initialiser threw {} while it was being loaded; a plugin "
      "must not throw before its factory is called\n",
      g_loading_file, detail::escaping_exception());
  std::fputs(message.c_str(), stderr);
  std::abort();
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
  check_elf(canonical);
  auto library = std::make_shared<Library>();
  {
    const PluginSite loading("plugin file", canonical.string());
    const PluginCallScope scope(loading, "its static initialisers (being loaded)");
    g_loading_file = canonical.string();
    const std::terminate_handler previous = std::set_terminate(report_throwing_static_initialiser);
    try {
      library->library.load(boost::dll::fs::path(canonical.string()),
                            boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
    } catch (const std::exception& e) {
      std::set_terminate(previous);
      throw PluginError(
          fmt::format("cannot load '{}' as a plugin: {}", canonical.string(), e.what()));
    }
    std::set_terminate(previous);
  }
  if (!library->library.has(kDescriptorSymbol)) {
    throw PluginError(
        fmt::format("'{}' is not a gainsched plugin: it exports no '{}' (end the "
                    "plugin's source with a GAINSCHED_EXPORT_... macro)",
                    canonical.string(), kDescriptorSymbol));
  }
  auto& describe = library->library.get<const PluginDescriptor*()>(kDescriptorSymbol);
  const PluginDescriptor* descriptor = describe();
  if (descriptor == nullptr) {
    throw PluginError(fmt::format("'{}' returned no plugin descriptor", canonical.string()));
  }
  library->info.abi_version = descriptor->abi_version;
  library->info.file = canonical;
  if (descriptor->abi_version == kAbiVersion) {
    library->info.kind = descriptor->kind;
    library->info.name = descriptor->name ? descriptor->name : "";
    library->info.version = descriptor->version ? descriptor->version : "";
    library->info.summary = descriptor->summary ? descriptor->summary : "";
  }
  check_descriptor(library->info, canonical);
  library->site = std::make_unique<PluginSite>(
      fmt::format("{} plugin '{}'", plugin_kind_name(library->info.kind), library->info.name),
      canonical.string());
  Dl_info where{};
  if (::dladdr(reinterpret_cast<const void*>(&describe), &where) != 0)
    library->base = where.dli_fbase;
  {
    const std::lock_guard lock(g_libraries_mutex);
    std::erase_if(g_libraries, [](const OpenedLibrary& l) { return l.handle.expired(); });
    g_libraries.push_back(
        {std::shared_ptr<const void>(library), library->base, library->site.get()});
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

PluginScan PluginLoader::scan() {
  PluginScan result;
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
      // Probed in a child: a candidate whose loading crashes or throws ends the child only.
      std::string problem = detail::elf_problem(file);
      if (problem.empty()) {
        auto probed = detail::probe_plugin(file);
        problem = probed.problem;
        if (problem.empty()) {
          try {
            check_descriptor(probed.info, file);
            probed.info.file = fs::weakly_canonical(file);
            result.plugins.push_back(std::move(probed.info));
          } catch (const PluginError& e) {
            problem = e.what();
          }
        }
      }
      if (!problem.empty())
        result.unusable.push_back({file, problem});
    }
  }
  std::stable_sort(result.plugins.begin(), result.plugins.end(),
                   [](const PluginInfo& a, const PluginInfo& b) {
                     return std::tie(a.kind, a.name) < std::tie(b.kind, b.name);
                   });
  return result;
}

std::vector<PluginInfo> PluginLoader::discover() {
  return scan().plugins;
}

std::shared_ptr<const PluginSite> plugin_site_of(const Plant& plant) {
  // A polymorphic object starts with its vtable pointer, and the vtable lies in the library that
  // defines the class.
  const void* vtable = *reinterpret_cast<const void* const*>(&plant);
  Dl_info where{};
  if (::dladdr(vtable, &where) != 0) {
    const std::lock_guard lock(g_libraries_mutex);
    for (const auto& library : g_libraries) {
      if (library.base != where.dli_fbase)
        continue;
      if (auto handle = library.handle.lock())
        return std::shared_ptr<const PluginSite>(std::move(handle), library.site);
    }
  }
  return std::make_shared<const PluginSite>("the plant", "");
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
    const PluginCallScope scope(*library->site, "its factory");
    object = factory(args);
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{} (reported by {} plugin '{}')", e.what(),
                                  plugin_kind_name(info.kind), info.name));
  } catch (const std::exception& e) {
    throw PluginFailure(fmt::format("{}: its factory threw: {}", describe_plugin(info), e.what()));
  } catch (...) {
    throw PluginFailure(
        fmt::format("{}: its factory threw a non-standard exception (not derived "
                    "from std::exception)",
                    describe_plugin(info)));
  }
  if (!object)
    throw PluginFailure(fmt::format("{}: its factory returned nothing", describe_plugin(info)));
  return PluginPtr<Base>(std::shared_ptr<const void>(library), std::move(object), info.name,
                         std::shared_ptr<const PluginSite>(library, library->site.get()));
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

PluginPtr<Estimator> PluginLoader::create_estimator(std::string_view name_or_path,
                                                    const EstimatorArgs& args) {
  return create_from<Estimator>(open(PluginKind::estimator, name_or_path), args);
}

namespace {

template <class T>
PluginPtr<T> clone_plugin_object(const PluginPtr<T>& object) {
  std::unique_ptr<T> copy;
  try {
    const PluginCallScope scope(object.site(), "clone()");
    copy = object->clone();
  } catch (const std::exception& e) {
    throw PluginFailure(fmt::format("{}: clone failed: {}", object.site().label(), e.what()));
  } catch (...) {
    throw PluginFailure(
        fmt::format("{}: clone failed: it threw a non-standard exception (not "
                    "derived from std::exception)",
                    object.site().label()));
  }
  if (!copy)
    throw PluginFailure(
        fmt::format("{}: clone failed: clone() returned nothing", object.site().label()));
  return object.adopt(std::move(copy));
}

}  // namespace

PluginPtr<Controller> clone_controller(const PluginPtr<Controller>& controller) {
  return clone_plugin_object(controller);
}

PluginPtr<Estimator> clone_estimator(const PluginPtr<Estimator>& estimator) {
  return clone_plugin_object(estimator);
}

struct SharedLibrary::Impl {
  boost::dll::shared_library library;
  fs::path file;
};

SharedLibrary::SharedLibrary(const fs::path& file) : impl_(std::make_unique<Impl>()) {
  std::error_code ec;
  impl_->file = fs::canonical(file, ec);
  if (ec)
    throw PluginNotFoundError(fmt::format("library '{}' does not exist", file.string()));
  const std::string problem = detail::elf_problem(impl_->file);
  if (!problem.empty()) {
    throw PluginError(
        fmt::format("'{}' is not a usable shared library: {}", impl_->file.string(), problem));
  }
  try {
    impl_->library.load(boost::dll::fs::path(impl_->file.string()),
                        boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    throw PluginError(fmt::format("cannot load '{}': {}", impl_->file.string(), e.what()));
  }
}

SharedLibrary::~SharedLibrary() = default;
SharedLibrary::SharedLibrary(SharedLibrary&&) noexcept = default;
SharedLibrary& SharedLibrary::operator=(SharedLibrary&&) noexcept = default;

void* SharedLibrary::symbol(const std::string& name) const {
  if (!impl_->library.has(name))
    return nullptr;
  return reinterpret_cast<void*>(&impl_->library.get<void()>(name));
}

const fs::path& SharedLibrary::file() const {
  return impl_->file;
}

}  // namespace gs
