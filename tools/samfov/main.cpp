#include <glog/logging.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <iostream>
#include <map>

#include "command.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/resources.hpp"

namespace samfov::cli {
std::vector<CommandEntry>& commandRegistry() {
  static std::vector<CommandEntry> registry;
  return registry;
}
}  // namespace samfov::cli

int main(int argc, char** argv) {
  using samfov::cli::commandRegistry;
  // Ceres reports a solver's termination on glog's ERROR stream even with logging_type SILENT;
  // samfov checks every Solve's summary itself, so only glog's fatal messages are shown.
  FLAGS_minloglevel = google::GLOG_FATAL;
  CLI::App app{
      "samfov: hierarchical control, perception and field-of-view optimisation for the "
      "DLR Suspended Aerial Manipulator (SAM)"};
  // The version and where the shipped files are found (core/resources.hpp), for bug reports
  // and for checking an install.
  app.set_version_flag("--version", [] {
    std::string data;
    try {
      data = samfov::dataDir();
    } catch (const samfov::Error& e) {
      data = std::string("not found: ") + e.what();
    }
    return std::string("samfov ") + SAMFOV_VERSION + "\ndata folder: " + data;
  });
  app.require_subcommand(1);
  std::sort(commandRegistry().begin(), commandRegistry().end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<std::string, std::function<int()>> runners;
  for (const auto& entry : commandRegistry()) runners[entry.name] = entry.setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const samfov::Error& e) {
    std::cerr << "samfov: error: " << e.what() << "\n";
    return 1;
  }
  for (const CLI::App* sub : app.get_subcommands()) {
    const std::string name = sub->get_name();
    try {
      return runners.at(name)();
    } catch (const samfov::Error& e) {
      std::cerr << "samfov " << name << ": error: " << e.what() << "\n";
      return 1;
    } catch (const std::exception& e) {
      std::cerr << "samfov " << name << ": internal error: " << e.what() << "\n";
      return 2;
    }
  }
  return 1;
}
