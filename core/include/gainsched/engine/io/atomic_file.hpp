#pragma once
// Output files are written to a temporary sibling and renamed into place, so an interrupted run
// never leaves a half-written file under the final name; read_file reads such a file back.
//
// Every writer goes through check_write_target(): a name that exists is replaced (a file) or
// written into (a folder) only when it already is one. A device (/dev/null), a FIFO, a socket,
// a folder where a file is expected, a file where a folder is expected, and a symbolic link where
// a file is expected are refused with a ConfigError naming the path and what it is. A symbolic
// link is refused as a file because renaming over it would replace the link (not the file it
// names) and writing through it would write wherever it points (the reason careful writers
// open with O_NOFOLLOW); a symbolic link to a folder is that folder (as for `mkdir -p`).

#include <filesystem>
#include <string>
#include <string_view>

namespace gs {

/// What a writer expects to find at a name it writes.
enum class WriteTarget { file, folder };

/// Nothing, when `path` does not exist or is what `expected` says (a regular file, not a
/// symbolic link; a folder, or a symbolic link to one). Otherwise ConfigError
/// "cannot write '<path>': it is <a character device|a FIFO|...>, not a regular file|folder ...".
void check_write_target(const std::filesystem::path& path, WriteTarget expected);

/// Creates `folder` and its missing parents (std::filesystem::create_directories) after
/// check_write_target(folder, WriteTarget::folder) and the same check of the first existing
/// parent; ConfigError naming the folder when it cannot be created. True when it was created.
bool create_folder(const std::filesystem::path& folder);

/// check_write_target(file, WriteTarget::file), the missing parent folders (create_folder), then
/// the contents written whole to temporary_sibling(file) and renamed over `file`.
void write_file_atomically(const std::filesystem::path& file, std::string_view contents);

/// The temporary sibling a file is written under before it is renamed into place:
/// ".<name>.tmp.<pid>" in the same folder (a rename within one file system is atomic).
std::filesystem::path temporary_sibling(const std::filesystem::path& file);

/// Renames `temporary` (written whole by the caller, e.g. by gnuplot) to `file`, after
/// check_write_target(file, WriteTarget::file); Error naming both when it cannot, and the
/// temporary is removed then (and on a refusal).
void rename_into_place(const std::filesystem::path& temporary, const std::filesystem::path& file);

/// Removes, in `folder` and every folder under it, the temporaries of temporary_sibling()'s
/// naming pattern: a process killed between writing and renaming leaves one behind. Only for a
/// folder this process has claimed (no other writer can be using one). Returns how many went.
std::size_t remove_stale_temporaries(const std::filesystem::path& folder);

/// The whole of `file`, byte for byte. Throws ConfigError "cannot read '<file>': <reason>" when
/// it cannot be opened or read.
std::string read_file(const std::filesystem::path& file);

}  // namespace gs
