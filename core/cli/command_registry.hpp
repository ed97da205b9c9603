#pragma once
// How a command joins the CLI: its register_* function (commands.hpp) adds a subcommand with its
// options and the function that runs it once the command line is parsed. main() adds them in the
// order of commands.hpp's kCommands (that of `gainsched --help`), then runs the one the line chose.

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace gs::cli {

/// Whether a command may run as several ranks of a distributed (MPI) job.
enum class Distribution {
  one_process,  ///< each rank would write the same files
  ranks,        ///< splits its work across the ranks
};

class CommandRegistry {
 public:
  /// The exit status of a command (errors propagate as exceptions; main() maps them to one).
  using Run = std::function<int()>;

  explicit CommandRegistry(CLI::App& app) : app_(app) {}

  /// Adds subcommand `name` and returns it, for its options; `run` reads what they parsed into
  /// (so it owns their targets, e.g. through a shared_ptr).
  CLI::App& add(const std::string& name, const std::string& description, Run run,
                Distribution distribution = Distribution::one_process);

  struct Command {
    CLI::App* subcommand;
    Run run;
    Distribution distribution;
  };
  /// The command the parsed line chose; nullptr if none.
  const Command* chosen() const;

  /// "'train' and 'run'": the commands that run distributed, in the order they were added.
  std::string distributed_names() const;

 private:
  CLI::App& app_;
  std::vector<Command> commands_;
};

}  // namespace gs::cli
