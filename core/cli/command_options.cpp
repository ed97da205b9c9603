#include "command_options.hpp"

#include <cerrno>
#include <cstdlib>
#include <string>

#include <fmt/format.h>

#include "gainsched/engine/training/thread_pool.hpp"

namespace gs::cli {

CLI::Validator whole_number(std::uint64_t low, std::uint64_t high, const std::string& meaning) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const bool digits =
            !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        errno = 0;
        const unsigned long long value = digits ? std::strtoull(text.c_str(), nullptr, 10) : 0;
        if (!digits || errno == ERANGE || value < low || value > high) {
          return fmt::format("{} is not {}: expected a whole number from {} to {}", text, meaning,
                             low, high);
        }
        return std::string();
      },
      fmt::format("{}..{}", low, high));
}

CLI::Validator folder() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return text.empty() ? std::string(
                                  "an empty folder name: give a folder, or leave the "
                                  "option out for the default")
                            : std::string();
      },
      "FOLDER");
}

void add_training_options(CLI::App& command, std::size_t& threads, std::string& out, bool& force,
                          std::string& resume, const std::string& resume_help) {
  command
      .add_option(
          "--threads", threads,
          fmt::format("Worker threads (0: every core; at most {})", ThreadPool::kMaxThreads))
      ->check(whole_number(0, ThreadPool::kMaxThreads, "a thread count"));
  auto* out_option = command.add_option("--out", out, "Output folder")->check(folder());
  auto* force_option = command.add_flag("--force", force, "Overwrite existing results");
  command.add_option("--resume", resume, resume_help)
      ->check(folder())
      ->excludes(out_option)
      ->excludes(force_option);
}

}  // namespace gs::cli
