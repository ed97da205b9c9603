#pragma once
// Finds, checks and opens plugins, and creates objects from them.
//
// A plugin is found by name (file gainsched-<kind>-<name>.so) in, in this order: directories added
// with add_directory() (an experiment's `plugin_paths`), the directories of GAINSCHED_PLUGIN_PATH
// (colon-separated), the plugin folder next to the core library (the build tree's, or the install
// prefix's), and the install prefix compiled in. A name containing '/' or ending in ".so" is a
// path.
//
// Every object created keeps its library loaded: PluginPtr owns the object and a share of the
// library, and destroys the object first.

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gainsched/crash_report.hpp"
#include "gainsched/plugin.hpp"

namespace gs {

struct PluginInfo {
  PluginKind kind = PluginKind::plant;
  std::string name;
  std::string version;
  std::string summary;
  std::uint32_t abi_version = 0;
  std::filesystem::path file;
};

template <class T>
class PluginPtr {
 public:
  PluginPtr() = default;
  /// An object made by the loader: `site` names the plugin (and keeps its library loaded).
  PluginPtr(std::shared_ptr<const void> library, std::unique_ptr<T> object, std::string name,
            std::shared_ptr<const PluginSite> site)
      : library_(std::move(library)),
        object_(std::move(object)),
        name_(std::move(name)),
        site_(std::move(site)) {}
  /// An object made in-process (tests): named "plugin '<name>'".
  PluginPtr(std::shared_ptr<const void> library, std::unique_ptr<T> object, std::string name)
      : library_(std::move(library)),
        object_(std::move(object)),
        name_(std::move(name)),
        site_(std::make_shared<const PluginSite>("plugin '" + name_ + "'", "")) {}
  PluginPtr(PluginPtr&&) noexcept = default;
  PluginPtr& operator=(PluginPtr&& other) noexcept {
    object_ = std::move(other.object_);  // the old object goes before its library
    library_ = std::move(other.library_);
    name_ = std::move(other.name_);
    site_ = std::move(other.site_);
    return *this;
  }
  ~PluginPtr() { object_.reset(); }

  T* operator->() const { return object_.get(); }
  T& operator*() const { return *object_; }
  T* get() const { return object_.get(); }
  explicit operator bool() const { return static_cast<bool>(object_); }
  /// The plugin's name, for messages.
  const std::string& plugin_name() const { return name_; }
  /// "<kind> plugin '<name>'" and its file, for messages and the crash report.
  const PluginSite& site() const { return *site_; }

  /// Wraps another object made by the same library (a clone) so it keeps the library too.
  template <class U>
  PluginPtr<U> adopt(std::unique_ptr<U> object) const {
    return PluginPtr<U>(library_, std::move(object), name_, site_);
  }

 private:
  std::shared_ptr<const void> library_;  // declared first: destroyed after object_
  std::unique_ptr<T> object_;
  std::string name_;
  std::shared_ptr<const PluginSite> site_;
};

/// A file named like a plugin that cannot be used, and why.
struct UnusablePluginFile {
  std::filesystem::path file;
  std::string problem;
};

/// What a scan of the search directories found.
struct PluginScan {
  std::vector<PluginInfo> plugins;           ///< sorted by kind and name
  std::vector<UnusablePluginFile> unusable;  ///< in search order
};

/// The plugin whose library defines `plant`'s class, or a site naming "the plant" for a plant
/// that is not a plugin's (a test's). A look-up, for set-up code, not the step loop.
std::shared_ptr<const PluginSite> plugin_site_of(const Plant& plant);

/// clone() of a controller, keeping its library loaded; plugin errors are reported by name.
PluginPtr<Controller> clone_controller(const PluginPtr<Controller>& controller);
/// clone() of an estimator, keeping its library loaded; plugin errors are reported by name.
PluginPtr<Estimator> clone_estimator(const PluginPtr<Estimator>& estimator);

class PluginLoader {
 public:
  PluginLoader();
  ~PluginLoader();
  PluginLoader(const PluginLoader&) = delete;
  PluginLoader& operator=(const PluginLoader&) = delete;

  /// Searched before the environment and the default folders.
  void add_directory(const std::filesystem::path& directory);
  /// Every directory searched, in order.
  std::vector<std::filesystem::path> search_directories() const;

  /// Creates an object; throws PluginNotFoundError, PluginKindError, PluginAbiError, PluginError
  /// (a file that fails the ELF check or is no plugin), or PluginFailure (the factory threw;
  /// ConfigErrors from it stay ConfigErrors, suffixed by name). The file is loaded in-process; a
  /// static initialiser that throws ends the process, with a message naming the file.
  PluginPtr<Plant> create_plant(std::string_view name_or_path, const PlantArgs& args);
  PluginPtr<Controller> create_controller(std::string_view name_or_path,
                                          const ControllerArgs& args);
  PluginPtr<Optimizer> create_optimizer(std::string_view name_or_path, const OptimizerArgs& args);
  PluginPtr<Estimator> create_estimator(std::string_view name_or_path, const EstimatorArgs& args);

  /// The descriptor of the plugin `name_or_path` is found at, checked against `kind`.
  PluginInfo find(PluginKind kind, std::string_view name_or_path);
  /// Every file named like a plugin (gainsched-*.so) in the search directories. Each is checked
  /// (ELF header and sizes) and then opened in a child process (fork), so a truncated file or a
  /// static initialiser that throws or crashes is reported in `unusable` and the scan goes on.
  PluginScan scan();
  /// scan().plugins.
  std::vector<PluginInfo> discover();

 private:
  struct Library;
  std::shared_ptr<Library> open(PluginKind kind, std::string_view name_or_path);
  std::shared_ptr<Library> open_file(const std::filesystem::path& file);

  std::vector<std::filesystem::path> added_directories_;
  std::vector<std::pair<std::filesystem::path, std::weak_ptr<Library>>> opened_;
};

}  // namespace gs
