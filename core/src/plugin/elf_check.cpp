#include "elf_check.hpp"

#include <elf.h>

#include <bit>
#include <cstring>
#include <fstream>
#include <vector>

#include <fmt/format.h>

namespace gs::detail {

namespace {

#if defined(__x86_64__)
constexpr Elf64_Half kMachine = EM_X86_64;
#elif defined(__aarch64__)
constexpr Elf64_Half kMachine = EM_AARCH64;
#elif defined(__powerpc64__)
constexpr Elf64_Half kMachine = EM_PPC64;
#elif defined(__riscv)
constexpr Elf64_Half kMachine = EM_RISCV;
#else
#error "elf_check.cpp: add this machine's ELF e_machine"
#endif
static_assert(sizeof(void*) == 8, "elf_check.cpp reads 64-bit ELF files only");

constexpr unsigned char kByteOrder =
    std::endian::native == std::endian::little ? ELFDATA2LSB : ELFDATA2MSB;

// Reads [offset, offset + size) of the file into `out`; false if the file is shorter.
bool read_at(std::ifstream& in, std::uint64_t offset, std::size_t size, void* out) {
  in.clear();
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(static_cast<char*>(out), static_cast<std::streamsize>(size));
  return static_cast<std::size_t>(in.gcount()) == size;
}

// offset + count * entry <= file_size, without overflowing.
bool table_fits(std::uint64_t offset, std::uint64_t count, std::uint64_t entry,
                std::uint64_t file_size) {
  if (offset > file_size)
    return false;
  return entry == 0 || count <= (file_size - offset) / entry;
}

}  // namespace

std::string elf_problem(const std::filesystem::path& file) {
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(file, ec);
  if (ec)
    return fmt::format("its size cannot be read: {}", ec.message());
  std::ifstream in(file, std::ios::binary);
  if (!in)
    return "it cannot be opened for reading";
  Elf64_Ehdr header{};
  if (size < sizeof header || !read_at(in, 0, sizeof header, &header)) {
    return fmt::format(
        "it is {} bytes long, shorter than an ELF header ({} bytes): not a shared "
        "library, or a truncated copy",
        size, sizeof header);
  }
  if (std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0)
    return "it is not an ELF file (no ELF magic number at its start)";
  if (header.e_ident[EI_CLASS] != ELFCLASS64)
    return "it is a 32-bit ELF file; this gainsched is 64-bit";
  if (header.e_ident[EI_DATA] != kByteOrder)
    return "its byte order is not this machine's";
  if (header.e_type != ET_DYN)
    return fmt::format("it is an ELF file of type {}, not a shared library", header.e_type);
  if (header.e_machine != kMachine) {
    return fmt::format("it is built for another architecture (ELF machine {}, this one is {})",
                       header.e_machine, kMachine);
  }
  if (header.e_phnum == 0 || header.e_phentsize != sizeof(Elf64_Phdr) ||
      !table_fits(header.e_phoff, header.e_phnum, header.e_phentsize, size)) {
    return fmt::format(
        "it is {} bytes long, but its program header table ({} entries at byte {}) "
        "does not fit in it (a truncated or partially copied file?)",
        size, header.e_phnum, header.e_phoff);
  }
  if (header.e_shnum != 0 &&
      (header.e_shentsize != sizeof(Elf64_Shdr) ||
       !table_fits(header.e_shoff, header.e_shnum, header.e_shentsize, size))) {
    return fmt::format(
        "it is {} bytes long, but its section header table ({} entries at byte {}) "
        "does not fit in it (a truncated or partially copied file?)",
        size, header.e_shnum, header.e_shoff);
  }
  std::vector<Elf64_Phdr> segments(header.e_phnum);
  if (!read_at(in, header.e_phoff, segments.size() * sizeof(Elf64_Phdr), segments.data()))
    return "its program header table cannot be read";
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const Elf64_Phdr& segment = segments[i];
    if (segment.p_filesz > size || segment.p_offset > size - segment.p_filesz) {
      return fmt::format(
          "it is {} bytes long, but its segment {} ends at byte {} (a truncated or "
          "partially copied file?)",
          size, i, segment.p_offset + segment.p_filesz);
    }
  }
  if (header.e_shnum != 0) {
    std::vector<Elf64_Shdr> sections(header.e_shnum);
    if (!read_at(in, header.e_shoff, sections.size() * sizeof(Elf64_Shdr), sections.data()))
      return "its section header table cannot be read";
    for (std::size_t i = 0; i < sections.size(); ++i) {
      const Elf64_Shdr& section = sections[i];
      if (section.sh_type == SHT_NOBITS)
        continue;
      if (section.sh_size > size || section.sh_offset > size - section.sh_size) {
        return fmt::format(
            "it is {} bytes long, but its section {} ends at byte {} (a truncated "
            "or partially copied file?)",
            size, i, section.sh_offset + section.sh_size);
      }
    }
  }
  return {};
}

}  // namespace gs::detail
