#pragma once
// Reading a whole file that a user names: an experiment file, an include, open_loop's input CSV.
// What the file is and how large it is are checked before it is opened or anything is allocated:
// a FIFO would block open() (a hung `validate`), a device such as /dev/zero never ends, and a
// folder reads as an empty file on some systems.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace gs {

/// The whole of `file`. ConfigError, naming `what` (e.g. "input sequence") and the file, when it
/// does not exist, is a folder (`folder_hint` is added to that message, e.g. "give the YAML file
/// itself"), is not a regular file (a FIFO, device or socket: its type is read with stat(), it is
/// never opened), cannot be opened, or is more than `limit` bytes (`limit_name` names the
/// constant, e.g. "limits::experiment_file_bytes"). The size is checked before reading and
/// again while reading, so a file that grows in between is refused too.
std::string read_regular_file(const std::filesystem::path& file, std::string_view what,
                              std::uintmax_t limit, std::string_view limit_name,
                              std::string_view folder_hint = {});

}  // namespace gs
