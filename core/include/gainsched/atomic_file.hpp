#pragma once
// Output files are written to a temporary sibling and renamed into place, so an interrupted run
// never leaves a half-written file under the final name.

#include <filesystem>
#include <string_view>

namespace gs {

void write_file_atomically(const std::filesystem::path& file, std::string_view contents);

}  // namespace gs
