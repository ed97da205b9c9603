#pragma once
// Output folders of the CLI commands.

#include <filesystem>
#include <initializer_list>

namespace gs::cli {

/// Creates `out`, refusing (ConfigError) when one of `files` exists there and `force` is false:
/// results are never overwritten silently.
void prepare_output(const std::filesystem::path& out, std::initializer_list<const char*> files,
                    bool force);

}  // namespace gs::cli
