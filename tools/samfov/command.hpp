#pragma once
/// @file
/// Subcommand registry of the `samfov` CLI. Each cmd_<name>.cpp registers one subcommand with a
/// static Registrar; main() parses and runs the chosen one. A subcommand's runner returns the exit
/// code; samfov::Error thrown from it becomes one "samfov <cmd>: error: ..." line and exit 1.

#include <functional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace samfov::cli {

/// Adds a subcommand to `app` and returns the function that runs it after parsing.
using CommandSetup = std::function<std::function<int()>(CLI::App& app)>;

struct CommandEntry {
  std::string name;
  CommandSetup setup;
};

std::vector<CommandEntry>& commandRegistry();

struct Registrar {
  Registrar(const std::string& name, CommandSetup setup) {
    commandRegistry().push_back({name, std::move(setup)});
  }
};

}  // namespace samfov::cli
