#pragma once
// An FMU archive unpacked into a private temporary folder (mode 0700, under the system's temporary
// directory), removed when the object goes, and at the latest when the process exits or the
// plugin is unloaded: a folder still held then is removed by a process-wide registry.

#include <filesystem>
#include <string>

namespace gs::fmu {

class UnpackedFmu {
 public:
  /// Unpacks `archive`; throws ConfigError naming the archive when it is no readable zip or holds
  /// an entry that would land outside the folder.
  explicit UnpackedFmu(const std::filesystem::path& archive);
  ~UnpackedFmu();
  UnpackedFmu(const UnpackedFmu&) = delete;
  UnpackedFmu& operator=(const UnpackedFmu&) = delete;

  const std::filesystem::path& folder() const { return folder_; }
  const std::filesystem::path& archive() const { return archive_; }

 private:
  std::filesystem::path archive_;
  std::filesystem::path folder_;
};

}  // namespace gs::fmu
