// Shared pieces of the umbra command-line program: every subcommand registers itself on the
// CLI11 app and returns a function that runs it.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace umbra::cli {

// Options every subcommand understands.
struct GlobalOptions {
  bool quiet = false;
  bool json = false;
};

using Runner = std::function<int()>;

// A finite number >= 0. CLI11's NonNegativeNumber reports its range with the largest double
// printed in full, and "not in range" also for text that is no number at all.
inline CLI::Validator NonNegative() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(value, v) || !std::isfinite(v) || v < 0)
          return "expected a finite number >= 0, got '" + value + "'";
        return {};
      },
      "NUMBER >= 0");
}

// Each returns the subcommand's runner; `global` outlives the run.
Runner AddModelCommands(CLI::App& app, GlobalOptions& global);
Runner AddImportBvhCommand(CLI::App& app, GlobalOptions& global);
Runner AddExportCommands(CLI::App& app, GlobalOptions& global);
Runner AddEvalCommand(CLI::App& app, GlobalOptions& global);
Runner AddSimulateCommand(CLI::App& app, GlobalOptions& global);
Runner AddTrackCommand(CLI::App& app, GlobalOptions& global);
Runner AddExperimentCommand(CLI::App& app, GlobalOptions& global);
Runner AddOverlayCommand(CLI::App& app, GlobalOptions& global);
Runner AddCaptureCommands(CLI::App& app, GlobalOptions& global);
Runner AddCalibrateCommands(CLI::App& app, GlobalOptions& global);
Runner AddSegmentCommand(CLI::App& app, GlobalOptions& global);
Runner AddInitCommand(CLI::App& app, GlobalOptions& global);
Runner AddGraphCommands(CLI::App& app, GlobalOptions& global);
Runner AddLabelCommands(CLI::App& app, GlobalOptions& global);
Runner AddSequenceCommand(CLI::App& app, GlobalOptions& global);
// `umbra experiment activities` and `umbra experiment motion-model` (thesis 6.2), registered on
// the experiment command.
Runner AddLearnExperiments(CLI::App* experiment, GlobalOptions& global);

// Prints a JSON document on stdout (one line per document, for scripts).
void PrintJson(const nlohmann::json& j);

}  // namespace umbra::cli
