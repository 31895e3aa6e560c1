// The thesis's simulation experiments (4.6.1), reproduced on clean simulated recordings of real
// motion capture: the true pose is known, so the sampling strategies are compared exactly.
//   cameras   camera count 1 to 6 on the thesis-6 rig (Fig. 4.16), PS
//   upper     SIR, APF, PS, IHS, BIHS on upper-body motion, 21 d.o.f. (Fig. 4.17)
//   full      APF, APF-CSD, PS, IHS, BIHS on the tracking set, 41 d.o.f. (Fig. 4.18-4.20)
//   adaptive  APF and BIHS with and without adaptive sample sets (Fig. 4.26)
// All runs of one experiment use the same evaluation budget per frame.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace umbra::experiment {

struct ExperimentOptions {
  // Full-body clips: BVH files, umbra motion files or builtin:NAME.
  std::vector<std::string> clips;
  // The clip whose upper-body motion is used for "upper" (legs and pelvis held still).
  std::string upper_clip;
  std::vector<std::string> experiments = {"cameras", "upper", "full", "adaptive"};
  int frames = 50;
  int start = 0;
  int budget = 10000;  // particle evaluations per frame for every run
  std::uint64_t seed = 1;
  int threads = 0;
  std::filesystem::path out;
  std::function<void(const std::string& run, int done, int total)> progress;
};

struct RunResult {
  std::string experiment, clip, strategy, set;
  int cameras = 0;
  int frames = 0;
  double mean_mm = 0;  // mean over frames of the per-frame mean joint error
  double max_mm = 0;   // largest per-frame maximum
  double evaluations_per_frame = 0;
  double seconds_per_frame = 0;
  std::vector<double> frame_mean_mm, frame_max_mm;
};

// Runs the experiments (simulating each recording once into out/captures) and writes
// out/results.md, out/results.csv and a plot per experiment and clip (out/plots/*.png).
// Throws InputError for unknown experiment names or clips.
std::vector<RunResult> RunExperiments(const ExperimentOptions& options);

// The markdown table of `results` (also written to results.md).
std::string ResultsTable(const std::vector<RunResult>& results);

}  // namespace umbra::experiment
