#pragma once
// A shared library that is not a gainsched plugin (an FMU's binary, say), opened through the same
// loader as plugins: the same ELF check first, the same Boost.DLL file (plugin_loader.cpp), so a
// plugin that loads foreign code never calls dlopen itself.

#include <filesystem>
#include <memory>
#include <string>

namespace gs {

class SharedLibrary {
 public:
  /// Opens `file` with every symbol resolved now and kept local. Throws PluginNotFoundError when
  /// the file does not exist and PluginError, naming the file, when it is no loadable library.
  explicit SharedLibrary(const std::filesystem::path& file);
  ~SharedLibrary();
  SharedLibrary(SharedLibrary&&) noexcept;
  SharedLibrary& operator=(SharedLibrary&&) noexcept;
  SharedLibrary(const SharedLibrary&) = delete;
  SharedLibrary& operator=(const SharedLibrary&) = delete;

  /// The address of the exported symbol `name`, or nullptr when the library exports none.
  void* symbol(const std::string& name) const;
  const std::filesystem::path& file() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gs
