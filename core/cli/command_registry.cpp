#include "command_registry.hpp"

#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace gs::cli {

CLI::App& CommandRegistry::add(const std::string& name, const std::string& description, Run run,
                               Distribution distribution) {
  CLI::App* subcommand = app_.add_subcommand(name, description);
  commands_.push_back(Command{subcommand, std::move(run), distribution});
  return *subcommand;
}

const CommandRegistry::Command* CommandRegistry::chosen() const {
  for (const auto& command : commands_) {
    if (*command.subcommand)
      return &command;
  }
  return nullptr;
}

std::string CommandRegistry::distributed_names() const {
  std::vector<std::string> names;
  for (const auto& command : commands_) {
    if (command.distribution == Distribution::ranks)
      names.push_back(fmt::format("'{}'", command.subcommand->get_name()));
  }
  if (names.size() < 2)
    return fmt::format("{}", fmt::join(names, ""));
  const std::string last = names.back();
  names.pop_back();
  return fmt::format("{} and {}", fmt::join(names, ", "), last);
}

}  // namespace gs::cli
