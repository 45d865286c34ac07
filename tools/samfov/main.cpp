#include <glog/logging.h>
#include <yaml-cpp/exceptions.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <filesystem>
#include <ios>
#include <iostream>
#include <map>
#include <new>

#include "command.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/resources.hpp"

namespace samfov::cli {
std::vector<CommandEntry>& commandRegistry() {
  static std::vector<CommandEntry> registry;
  return registry;
}
}  // namespace samfov::cli

namespace {

// A message on one line: newlines (OpenCV's, CLI11's) become spaces, trailing blanks go.
std::string oneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

// "samfov calib hand-eye": the subcommands parsed so far (also after a failed parse).
std::string commandName(const CLI::App& app) {
  std::string name = "samfov";
  const CLI::App* current = &app;
  while (true) {
    const auto subs = current->get_subcommands();
    if (subs.empty()) break;
    current = subs.front();
    name += " " + current->get_name();
  }
  return name;
}

// The one catch at the CLI boundary, called from a catch block. Exit codes (README, Errors and
// exit codes): 1 for bad input, whichever library noticed it (samfov::Error, OpenCV, yaml-cpp,
// nlohmann::json, the filesystem, a stream, memory); 2 for anything else, which is a bug.
int reportCurrentException(const std::string& command) {
  const std::string error = command + ": error: ";
  try {
    throw;
  } catch (const samfov::Error& e) {
    std::cerr << error << oneLine(e.what()) << "\n";
  } catch (const cv::Exception& e) {
    std::cerr << error << "OpenCV: " << oneLine(e.err) << " (in " << e.func << ")\n";
  } catch (const YAML::Exception& e) {
    std::cerr << error << "YAML: " << oneLine(e.what()) << "\n";
  } catch (const nlohmann::json::exception& e) {
    std::cerr << error << "JSON: " << oneLine(e.what()) << "\n";
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << error << oneLine(e.what()) << "\n";
  } catch (const std::ios_base::failure& e) {
    std::cerr << error << "I/O: " << oneLine(e.what()) << "\n";
  } catch (const std::bad_alloc&) {
    std::cerr << error << "out of memory (an input too large for this machine?)\n";
  } catch (const std::exception& e) {
    std::cerr << command << ": internal error (a bug, please report it): " << oneLine(e.what())
              << "\n";
    return 2;
  } catch (...) {
    std::cerr << command << ": internal error (a bug, please report it): unknown exception\n";
    return 2;
  }
  return 1;
}

}  // namespace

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
    // --help and --version exit 0 as CLI11 prints them; every other parse error (a bad or
    // missing option, a value outside its range) is one line and exit 1, not CLI11's own codes.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    const std::string command = commandName(app);
    std::cerr << command << ": error: " << oneLine(e.what()) << " (" << command << " --help)\n";
    return 1;
  } catch (...) {
    return reportCurrentException(commandName(app));
  }
  for (const CLI::App* sub : app.get_subcommands()) {
    const std::string name = sub->get_name();
    try {
      return runners.at(name)();
    } catch (...) {
      return reportCurrentException("samfov " + name);
    }
  }
  return 1;
}
