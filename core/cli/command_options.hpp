#pragma once
// Option checks and options that more than one command takes.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

#include <CLI/CLI.hpp>

namespace gs::cli {

/// The largest --seed (every seed is allowed).
inline constexpr std::uint64_t kAnySeed = std::numeric_limits<std::uint64_t>::max();

/// A whole number in [low, high], written in digits: CLI11's own range checks print their bound
/// as a 309-digit double and its conversion saturates at 2^64 - 1 instead of refusing. `meaning`
/// names it in the error ("a seed").
CLI::Validator whole_number(std::uint64_t low, std::uint64_t high, const std::string& meaning);

/// A folder option given as "", which would otherwise silently mean the default one.
CLI::Validator folder();

/// --threads, --out and --force of the commands that train, and --resume, which continues a run
/// in its own folder and so takes neither --out nor --force.
void add_training_options(CLI::App& command, std::size_t& threads, std::string& out, bool& force,
                          std::string& resume, const std::string& resume_help);

}  // namespace gs::cli
