// umbra: markerless human motion capture from calibrated cameras. This file only wires the
// subcommands; the work happens in the library.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "umbra/util/error.h"

namespace {

// CLI11's message of a parse error in umbra's words where CLI11's own are unclear ("1 required
// TEXT missing", "At Most 1 required but received 2", "The following argument was not
// expected"); any other message is CLI11's. `chosen` is the deepest subcommand parsed.
std::string ParseErrorMessage(const CLI::ParseError& e, const CLI::App& chosen) {
  const std::string what = e.what();
  std::smatch m;
  if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
    std::string out;
    const size_t colon = what.find(": ");
    std::istringstream words(colon == std::string::npos ? what : what.substr(colon + 2));
    for (std::string w; words >> w;)
      out += (out.empty() ? "" : "; ") +
             std::string(w[0] == '-' ? "unknown option '" : "unexpected argument '") + w + "'";
    return out.empty() ? what : out;
  }
  static const std::regex missing(R"(^(\S+): [0-9]+ required .* missing$)");
  if (std::regex_match(what, m, missing)) return m[1].str() + ": a value is missing";
  static const std::regex repeated(R"(^(\S+): At Most [0-9]+ required but received ([0-9]+)$)");
  if (std::regex_match(what, m, repeated))
    return m[1].str() + ": given " + m[2].str() + " times; give it once";
  if (what == "A subcommand is required") {
    std::string names;
    for (const CLI::App* sub : chosen.get_subcommands({}))
      names += (names.empty() ? "" : ", ") + sub->get_name();
    return "a subcommand is required (" + names + ")";
  }
  return what;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "umbra - markerless human motion capture and activity interpretation from calibrated "
      "video cameras.\nRun 'umbra <command> --help' for a command's options."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "umbra 0.1.0");
  umbra::cli::GlobalOptions global;

  // Each Add*Command registers its subcommands and returns a runner that returns -1 when none
  // of them was chosen.
  const std::vector<umbra::cli::Runner> runners = {
      umbra::cli::AddModelCommands(app, global),     umbra::cli::AddImportBvhCommand(app, global),
      umbra::cli::AddExportCommands(app, global),    umbra::cli::AddEvalCommand(app, global),
      umbra::cli::AddSimulateCommand(app, global),   umbra::cli::AddTrackCommand(app, global),
      umbra::cli::AddExperimentCommand(app, global), umbra::cli::AddOverlayCommand(app, global),
      umbra::cli::AddCaptureCommands(app, global),   umbra::cli::AddCalibrateCommands(app, global),
      umbra::cli::AddSegmentCommand(app, global),    umbra::cli::AddInitCommand(app, global),
      umbra::cli::AddGraphCommands(app, global),     umbra::cli::AddLabelCommands(app, global),
      umbra::cli::AddSequenceCommand(app, global),
  };

  // CLI11 answers an unknown first word with "A subcommand is required"; name the word.
  if (argc > 1 && argv[1][0] != '\0') {
    const std::string first = argv[1];
    bool known = first == "-h" || first == "--help" || first == "--version";
    for (const CLI::App* sub : app.get_subcommands({})) known = known || sub->check_name(first);
    if (!known) {
      std::fprintf(stderr,
                   "umbra: error: %s '%s'; run 'umbra --help' for the commands and options\n",
                   first[0] == '-' ? "unknown option" : "unknown command", first.c_str());
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0 (CLI11 prints them); every other parse error is the user's:
    // one line in umbra's words naming the command, exit 2 (README), not CLI11's codes 104-109.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::string command = "umbra";
    const CLI::App* chosen = &app;
    while (!chosen->get_subcommands().empty()) {
      chosen = chosen->get_subcommands().front();
      command += " " + chosen->get_name();
    }
    std::fprintf(stderr, "%s: error: %s\nRun '%s --help' for its arguments and options.\n",
                 command.c_str(), ParseErrorMessage(e, *chosen).c_str(), command.c_str());
    return 2;
  }
  spdlog::set_level(global.quiet ? spdlog::level::warn : spdlog::level::info);
  spdlog::set_pattern("%^%l%$: %v");
  try {
    for (const auto& runner : runners) {
      const int rc = runner();
      if (rc >= 0) return rc;
    }
    std::fprintf(stderr, "umbra: no command ran\n");
    return 2;
  } catch (const umbra::InputError& e) {
    std::fprintf(stderr, "umbra: error: %s\n", e.what());
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user named cannot be read, written or created (permissions, a file where a
    // folder should be): an input error, reported with the path.
    std::fprintf(stderr, "umbra: error: %s: %s\n",
                 e.path1().empty() ? "(path)" : e.path1().string().c_str(),
                 e.code().message().c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "umbra: unexpected error: %s\n", e.what());
    return 3;
  }
}
