#pragma once
// Output folders of the CLI commands: claimed by one process at a time, and never overwritten
// without --force.

#include <filesystem>
#include <initializer_list>
#include <string>

#include <nlohmann/json.hpp>

namespace gs::cli {

/// An output folder held by this process: the lock file `.gainsched.lock` in it, created with
/// O_EXCL and holding the pid, host, command line and start time, removed when the claim ends
/// (also when an exception unwinds past it, and on SIGTERM, SIGINT and SIGHUP). A second
/// process is refused (ConfigError naming the holder); a lock whose pid no longer runs on this
/// host is stale and taken over, with a note on stderr. A folder the claim created is removed
/// again when the claim ends with the folder empty (a command refused before writing anything
/// leaves no folder behind).
class OutputClaim {
 public:
  static constexpr const char* kLockName = ".gainsched.lock";

  /// Creates `out` if needed and claims it.
  explicit OutputClaim(const std::filesystem::path& out);
  OutputClaim() = default;  // holds nothing
  ~OutputClaim();
  OutputClaim(OutputClaim&& other) noexcept;
  OutputClaim& operator=(OutputClaim&& other) noexcept;
  OutputClaim(const OutputClaim&) = delete;
  OutputClaim& operator=(const OutputClaim&) = delete;

 private:
  void release() noexcept;
  std::filesystem::path lock_;
  bool created_folder_ = false;
};

/// Claims `out` (OutputClaim), removes the temporaries an interrupted writer left there
/// (remove_stale_temporaries), and refuses (ConfigError) when one of `outputs` (files or
/// folders the command writes) exists there and `force` is false: results are never
/// overwritten silently. With `force` they are overwritten as they are written.
OutputClaim prepare_output(const std::filesystem::path& out,
                           std::initializer_list<const char*> outputs, bool force);
/// prepare_output() for a folder this process has claimed already.
void refuse_existing_outputs(const std::filesystem::path& out,
                             std::initializer_list<const char*> outputs, bool force);

/// results/<experiment>/<leaf>, the folder of a command given no --out; ConfigError when the
/// names would lead it out of results/ (path_inside).
std::filesystem::path default_output_folder(const std::string& experiment, const std::string& leaf);

/// Prints one line per limit of `constraints` (violations_to_json of a scenario's rollouts):
/// how many rollouts violated it and the worst of each metric.
void print_violations(const nlohmann::json& constraints);

}  // namespace gs::cli
