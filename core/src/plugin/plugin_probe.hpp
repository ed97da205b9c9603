#pragma once
// Opening a candidate plugin in a child process, so that whatever its loading does (a static
// initialiser that throws, aborts or crashes, a library that cannot be mapped) ends the child, not
// the listing. Used where a folder is scanned (`gainsched plugins`, the list of plugins a failed
// look-up offers); the plugin an experiment names is loaded in-process after the ELF check.

#include <chrono>
#include <filesystem>
#include <string>

#include "gainsched/plugin_loader.hpp"

namespace gs::detail {

struct ProbedPlugin {
  /// Empty when the file is a plugin of this ABI; otherwise why it is unusable.
  std::string problem;
  PluginInfo info;  ///< its descriptor when `problem` is empty
};

/// How long a probe may take before it is killed and the file reported as hanging.
inline constexpr std::chrono::seconds kProbeTimeout{10};

/// What the exception being handled is ("std::runtime_error (static init)"), for a terminate
/// handler: an exception thrown by a static initialiser cannot unwind through the dynamic loader,
/// so the runtime calls std::terminate with it instead of letting it reach dlopen()'s caller.
std::string escaping_exception();

/// Forks, loads `file` in the child and reads its descriptor there; the parent reports it.
/// The file has passed elf_problem() already.
ProbedPlugin probe_plugin(const std::filesystem::path& file);

}  // namespace gs::detail
