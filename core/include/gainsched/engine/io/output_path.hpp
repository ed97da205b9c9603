#pragma once
// Where a result file goes. Names from the experiment (controllers, scenarios, loops) become
// parts of file names; the experiment loader refuses names that are not identifiers, and every
// writer also joins its names through path_inside(), so that no name, however it got past the
// loader (the library API, a future key), can put a file outside the output folder.

#include <filesystem>

namespace gs {

/// `folder / relative`, once it is certain to stay inside `folder`: both are resolved
/// (std::filesystem::weakly_canonical, so "..", "." and symbolic links of existing parts are
/// followed), and anything that resolves to `folder` itself or outside it, an absolute
/// `relative` or an empty one is refused with a ConfigError naming the name, where it resolves
/// to, and the folder.
std::filesystem::path path_inside(const std::filesystem::path& folder,
                                  const std::filesystem::path& relative);

}  // namespace gs
