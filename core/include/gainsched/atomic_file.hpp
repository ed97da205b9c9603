#pragma once
// Output files are written to a temporary sibling and renamed into place, so an interrupted run
// never leaves a half-written file under the final name; read_file reads such a file back.

#include <filesystem>
#include <string>
#include <string_view>

namespace gs {

void write_file_atomically(const std::filesystem::path& file, std::string_view contents);

/// The whole of `file`, byte for byte. Throws ConfigError "cannot read '<file>': <reason>" when
/// it cannot be opened or read.
std::string read_file(const std::filesystem::path& file);

}  // namespace gs
