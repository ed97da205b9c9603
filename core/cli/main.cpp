#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "gainsched/config.hpp"
#include "gainsched/crash_report.hpp"
#include "gainsched/engine/distributed/distributed.hpp"
#include "gainsched/error.hpp"
#include "gainsched/version.hpp"
#include "stop_notice.hpp"

namespace {

// Prints `error` (rank 0 alone, unless another rank fails on its own) and returns its status. In
// a distributed run, an error the other ranks do not know of may leave them waiting in a
// collective step forever: that one ends the whole job.
int report(const std::exception_ptr& error) {
  namespace distributed = gs::distributed;
  const int status = distributed::exit_status(error);
  std::string message;
  try {
    std::rethrow_exception(error);
  } catch (const distributed::PeerFailure&) {
    return status;  // rank 0 prints the failure
  } catch (const std::exception& e) {
    message = e.what();
  } catch (...) {
    // Every plugin call turns these into a PluginFailure naming the plugin; one reaching here
    // was thrown by code that is not a plugin's.
    message = "a non-standard exception (not derived from std::exception) reached the top level";
  }
  if (distributed::job_size() == 1) {
    std::fprintf(stderr, "error: %s\n", message.c_str());
    return status;
  }
  const std::string text =
      distributed::is_job_root()
          ? fmt::format("error: {}", message)
          : fmt::format("error: {}: {}", distributed::describe_rank(distributed::rank()), message);
  if (!distributed::peers_informed())
    distributed::abort_job(text, status);
  std::fprintf(stderr, "%s\n", text.c_str());
  return status;
}

// "unknown command 'frobnicate'" (CLI11 says only that a subcommand is required), with the
// nearest command when one is close; empty when argv's first word is no such mistake.
std::string unknown_command(int argc, char** argv, const CLI::App& app) {
  if (argc < 2 || argv[1][0] == '-')
    return "";
  std::vector<std::string> names;
  for (const auto* command : app.get_subcommands({}))
    names.push_back(command->get_name());
  for (const auto& name : names) {
    if (name == argv[1])
      return "";
  }
  const std::string nearest = gs::nearest_name(argv[1], names);
  return fmt::format("unknown command '{}'{}; the commands are {} (gainsched --help says more)",
                     argv[1], nearest.empty() ? "" : fmt::format(" (did you mean '{}'?)", nearest),
                     fmt::join(names, ", "));
}

}  // namespace

int main(int argc, char** argv) {
  // First, so that a plugin crashing at any point (even while MPI starts) is named.
  gs::install_crash_report();
  gs::cli::remove_temporary_folders_when_stopped();
  const gs::distributed::Session session(argc, argv);
  CLI::App app{"gainsched: gain scheduling and control-informed reinforcement learning"};
  app.set_version_flag("--version", std::string("gainsched ") + gs::kVersion);
  app.require_subcommand(1);

  gs::cli::CommandRegistry commands(app);
  for (const auto register_command : gs::cli::kCommands)
    register_command(commands);

  if (const std::string mistake = unknown_command(argc, argv, app); !mistake.empty()) {
    if (gs::distributed::is_root())
      std::fprintf(stderr, "error: %s\n", mistake.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Every rank parses the same line; one says what is wrong with it.
    if (!gs::distributed::is_root())
      return e.get_exit_code() == 0 ? 0 : 2;
    return app.exit(e) == 0 ? 0 : 2;
  }

  const gs::cli::CommandRegistry::Command* chosen = commands.chosen();
  if (chosen == nullptr)
    return 2;
  if (gs::distributed::size() > 1 && chosen->distribution != gs::cli::Distribution::ranks) {
    // Each rank would write the same files: only the commands that split their work run here.
    if (gs::distributed::is_root()) {
      std::fprintf(stderr,
                   "error: only %s run distributed; start '%s' without mpirun (or with -n 1)\n",
                   commands.distributed_names().c_str(), chosen->subcommand->get_name().c_str());
    }
    return 2;
  }

  try {
    return chosen->run();
  } catch (...) {
    return report(std::current_exception());
  }
}
