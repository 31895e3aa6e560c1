// umbra: markerless human motion capture from calibrated cameras. This file only wires the
// subcommands; the work happens in the library.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "cli.h"
#include "umbra/util/error.h"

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
    // --help and --version exit 0; every other parse error is the user's: exit 2 (README), not
    // CLI11's own codes 104-109.
    return app.exit(e) == 0 ? 0 : 2;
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
