#pragma once
// A file is mapped by dlopen() only after this check: a truncated or junk file named like a
// plugin would otherwise be mapped past its end and kill the process with SIGBUS on first touch.

#include <filesystem>
#include <string>

namespace gs::detail {

/// Empty when `file` is a shared object this process can map (an ELF file of this machine's
/// class, byte order and architecture, whose program and section headers and every segment lie
/// inside the file); otherwise what is wrong with it, e.g. "it is 3000 bytes long, but its
/// segment 2 ends at byte 16384 (a truncated or partially copied file?)".
std::string elf_problem(const std::filesystem::path& file);

}  // namespace gs::detail
