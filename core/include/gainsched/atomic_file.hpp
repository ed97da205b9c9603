#pragma once
// Output files are written to a temporary sibling and renamed into place, so an interrupted run
// never leaves a half-written file under the final name; read_file reads such a file back.

#include <filesystem>
#include <string>
#include <string_view>

namespace gs {

void write_file_atomically(const std::filesystem::path& file, std::string_view contents);

/// The temporary sibling a file is written under before it is renamed into place:
/// ".<name>.tmp.<pid>" in the same folder (a rename within one file system is atomic).
std::filesystem::path temporary_sibling(const std::filesystem::path& file);

/// Renames `temporary` (written whole by the caller, e.g. by gnuplot) to `file`; Error naming
/// both when it cannot, and the temporary is removed then.
void rename_into_place(const std::filesystem::path& temporary, const std::filesystem::path& file);

/// Removes, in `folder` and every folder under it, the temporaries of temporary_sibling()'s
/// naming pattern: a process killed between writing and renaming leaves one behind. Only for a
/// folder this process has claimed (no other writer can be using one). Returns how many went.
std::size_t remove_stale_temporaries(const std::filesystem::path& folder);

/// The whole of `file`, byte for byte. Throws ConfigError "cannot read '<file>': <reason>" when
/// it cannot be opened or read.
std::string read_file(const std::filesystem::path& file);

}  // namespace gs
