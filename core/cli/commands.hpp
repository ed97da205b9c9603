#pragma once
// The CLI's commands. Each register_* function, in its command's file, adds the subcommand, its
// options and what runs it (command_registry.hpp). kCommands is the one list of them, in the order
// of `gainsched --help`: besides its own file (and core/cli/CMakeLists.txt), a new command adds
// only its two lines here.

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

inline constexpr void (*kCommands[])(CommandRegistry&) = {
    register_simulate, register_train,  register_evaluate, register_run,
    register_analyze,  register_design, register_validate, register_plugins};

}  // namespace gs::cli
