#include "unpacked_fmu.hpp"

#include <unistd.h>
#include <zip.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs::fmu {
namespace {

namespace fs = std::filesystem;

// Folders not yet removed by their owner; whatever is left when the plugin's statics are
// destroyed (process exit or unload) goes then.
class FolderRegistry {
 public:
  void add(const fs::path& folder) {
    const std::lock_guard lock(mutex_);
    folders_.push_back(folder);
  }
  void remove(const fs::path& folder) {
    std::error_code ignored;
    fs::remove_all(folder, ignored);
    const std::lock_guard lock(mutex_);
    std::erase(folders_, folder);
  }
  ~FolderRegistry() {
    for (const auto& folder : folders_) {
      std::error_code ignored;
      fs::remove_all(folder, ignored);
    }
  }

 private:
  std::mutex mutex_;
  std::vector<fs::path> folders_;
};

FolderRegistry& registry() {
  static FolderRegistry folders;
  return folders;
}

fs::path make_private_folder(const fs::path& archive) {
  std::error_code ec;
  fs::path base = fs::temp_directory_path(ec);
  if (ec)
    base = "/tmp";
  std::string pattern = (base / fmt::format("gainsched-fmu-{}-XXXXXX", ::getpid())).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw ConfigError(
        fmt::format("FMU '{}': cannot create a temporary folder under '{}' to "
                    "unpack it into",
                    archive.string(), base.string()));
  }
  return pattern;
}

struct ArchiveCloser {
  void operator()(zip_t* archive) const { zip_discard(archive); }
};
struct EntryCloser {
  void operator()(zip_file_t* entry) const { zip_fclose(entry); }
};

// True when `name` (an archive entry) stays inside the folder it is unpacked into.
bool stays_inside(const std::string& name) {
  if (name.empty() || name.front() == '/')
    return false;
  const fs::path path(name);
  return std::none_of(path.begin(), path.end(), [](const fs::path& part) { return part == ".."; });
}

void unpack(const fs::path& archive, const fs::path& folder) {
  int error = 0;
  const std::unique_ptr<zip_t, ArchiveCloser> zip(zip_open(archive.c_str(), ZIP_RDONLY, &error));
  if (!zip) {
    zip_error_t reason;
    zip_error_init_with_code(&reason, error);
    const std::string text = zip_error_strerror(&reason);
    zip_error_fini(&reason);
    throw ConfigError(
        fmt::format("FMU '{}' is not a readable zip archive ({}): an FMU is a zip "
                    "holding modelDescription.xml and binaries/",
                    archive.string(), text));
  }
  const zip_int64_t count = zip_get_num_entries(zip.get(), 0);
  std::vector<char> buffer(1 << 16);
  for (zip_int64_t i = 0; i < count; ++i) {
    const auto index = static_cast<zip_uint64_t>(i);
    const char* raw_name = zip_get_name(zip.get(), index, 0);
    const std::string name = raw_name ? raw_name : "";
    if (!stays_inside(name)) {
      throw ConfigError(fmt::format("FMU '{}': entry '{}' would be unpacked outside its folder",
                                    archive.string(), name));
    }
    const fs::path target = folder / name;
    if (name.back() == '/') {
      fs::create_directories(target);
      continue;
    }
    fs::create_directories(target.parent_path());
    const std::unique_ptr<zip_file_t, EntryCloser> entry(zip_fopen_index(zip.get(), index, 0));
    std::ofstream out(target, std::ios::binary);
    if (!entry || !out) {
      throw ConfigError(fmt::format("FMU '{}': cannot unpack entry '{}' into '{}'",
                                    archive.string(), name, folder.string()));
    }
    zip_int64_t read = 0;
    while ((read = zip_fread(entry.get(), buffer.data(), buffer.size())) > 0)
      out.write(buffer.data(), static_cast<std::streamsize>(read));
    if (read < 0 || !out) {
      throw ConfigError(fmt::format("FMU '{}': entry '{}' is damaged or could not be written",
                                    archive.string(), name));
    }
  }
}

}  // namespace

UnpackedFmu::UnpackedFmu(const fs::path& archive) : archive_(archive) {
  if (!fs::is_regular_file(archive))
    throw ConfigError(fmt::format("FMU '{}' does not exist", archive.string()));
  folder_ = make_private_folder(archive);
  registry().add(folder_);
  try {
    unpack(archive, folder_);
  } catch (...) {
    registry().remove(folder_);
    throw;
  }
}

UnpackedFmu::~UnpackedFmu() {
  registry().remove(folder_);
}

}  // namespace gs::fmu
