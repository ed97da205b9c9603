#pragma once
// The CLI's commands. Each register_* function, in its command's file, adds the subcommand, its
// options and what runs it (command_registry.hpp); main() calls them in the order of
// `gainsched --help`.

#include "command_registry.hpp"

namespace gs::cli {

void register_simulate(CommandRegistry& commands);  // simulate_command.cpp
void register_train(CommandRegistry& commands);     // train_command.cpp
void register_evaluate(CommandRegistry& commands);  // evaluate_command.cpp
void register_run(CommandRegistry& commands);       // run_command.cpp
void register_analyze(CommandRegistry& commands);   // analyze_command.cpp
void register_design(CommandRegistry& commands);    // design_command.cpp
void register_validate(CommandRegistry& commands);  // simulate_command.cpp
void register_plugins(CommandRegistry& commands);   // simulate_command.cpp

}  // namespace gs::cli
