#include "output.hpp"

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs::cli {

void prepare_output(const std::filesystem::path& out, std::initializer_list<const char*> files,
                    bool force) {
  for (const char* file : files) {
    if (std::filesystem::exists(out / file) && !force) {
      throw ConfigError(fmt::format("'{}' already exists: choose another --out or pass --force",
                                    (out / file).string()));
    }
  }
  std::filesystem::create_directories(out);
}

}  // namespace gs::cli
