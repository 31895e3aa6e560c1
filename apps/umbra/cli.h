// Shared pieces of the umbra command-line program: every subcommand registers itself on the
// CLI11 app and returns a function that runs it.
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <filesystem>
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

// A finite number in [lo, hi]; refuses NaN, inf and text that is no number, and names the range
// (an unbounded size or rate would otherwise reach an allocation).
inline CLI::Validator InRange(double lo, double hi) {
  auto text = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.15g", v);
    return std::string(buf);
  };
  const std::string range = text(lo) + " to " + text(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& value) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(value, v) || !std::isfinite(v) || v < lo || v > hi)
          return "expected a number from " + range + ", got '" + value + "'";
        return {};
      },
      "NUMBER in [" + range + "]");
}

// A whole number (decimal digits, optional sign) in [lo, hi]: "1.5", "1e3", "-1" for an
// unsigned seed and 4294967297 for a 32-bit count are refused instead of converted.
inline CLI::Validator IntInRange(long long lo, long long hi) {
  const std::string range = std::to_string(lo) + " to " + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& value) -> std::string {
        const std::string expected =
            "expected a whole number from " + range + ", got '" + value + "'";
        std::size_t i = (!value.empty() && (value[0] == '-' || value[0] == '+')) ? 1 : 0;
        if (i == value.size() || value.size() > 20) return expected;
        for (std::size_t k = i; k < value.size(); ++k)
          if (value[k] < '0' || value[k] > '9') return expected;
        long long v = 0;
        try {
          v = std::stoll(value);
        } catch (const std::exception&) {
          return expected;
        }
        if (v < lo || v > hi) return expected;
        return {};
      },
      "INT in [" + range + "]");
}

// The folder of a capture given as its folder or its capture.toml (for the output checks).
inline std::filesystem::path CaptureFolder(const std::string& capture) {
  std::filesystem::path folder = capture;
  if (std::filesystem::is_regular_file(folder)) folder = folder.parent_path();
  return folder.empty() ? std::filesystem::path(".") : folder;
}

// A 3-vector as a JSON array [x, y, z] (for --json output).
inline nlohmann::json JsonVec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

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
