#include "gainsched/engine/io/output_path.hpp"

#include <algorithm>
#include <system_error>

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs {

namespace fs = std::filesystem;

fs::path path_inside(const fs::path& folder, const fs::path& relative) {
  const auto refuse = [&](const std::string& why) {
    throw ConfigError(fmt::format("refusing to write '{}' in the output folder '{}': {}",
                                  relative.string(), folder.string(), why));
  };
  if (relative.empty())
    refuse("the file name is empty");
  if (relative.has_root_path())
    refuse("it is an absolute path");
  std::error_code error;
  fs::path base = fs::weakly_canonical(fs::absolute(folder), error);
  if (error)
    refuse(fmt::format("the folder cannot be resolved: {}", error.message()));
  if (!base.has_filename() && base.has_relative_path())
    base = base.parent_path();  // "out/" names the same folder as "out"
  const fs::path resolved = fs::weakly_canonical(base / relative, error);
  if (error)
    refuse(fmt::format("the name cannot be resolved: {}", error.message()));
  // Compared part by part: "/out-other" is not inside "/out".
  const auto [in_base, in_resolved] =
      std::mismatch(base.begin(), base.end(), resolved.begin(), resolved.end());
  if (in_base != base.end() || in_resolved == resolved.end())
    refuse(fmt::format("it resolves to '{}', outside the folder", resolved.string()));
  return folder / relative;
}

}  // namespace gs
