// The self-trained motion model experiment (thesis 6.2.1): a recording in which the clips recur
// (learn::Concatenate, `repeat` times), simulated in the studio (clean silhouettes, 3 cameras
// of thesis-low3), tracked twice with the thesis's BIHS: with the general motion model alone
// and with the self-trained model starting from an empty graph. Reported: the fraction of frames
// that took a reduced path (known motion or no motion), evaluations and mean joint error of the
// self-trained run over those of plain BIHS.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace umbra::experiment {

struct MotionModelOptions {
  std::vector<std::string> clips;  // BVH files, motion files or builtin:NAME
  int repeat = 3;
  double blend_seconds = 0.5;
  std::string rig = "thesis-low3";
  std::string strategy = "bihs";
  std::uint64_t seed = 1;
  int threads = 0;
  double eps_sn_mm = 50.0;  // of the self-trained graph (thesis: 5 cm)
  // true: the thesis's BIHS without umbra's additions (polish, restarts, retries); false:
  // umbra's default BIHS. The self-trained run uses the same, scaled.
  bool thesis_only = false;
  std::filesystem::path out;
  std::filesystem::path cache;  // retargeted clips; empty: out/motions
  std::function<void(const std::string&)> progress;
};

struct MotionModelResult {
  int frames = 0;
  int known = 0, no_motion = 0, unknown = 0;
  double reduced_fraction = 0;
  std::int64_t plain_evaluations = 0, self_evaluations = 0;
  double evaluations_ratio = 0;
  double plain_mean_mm = 0, self_mean_mm = 0;
  double plain_max_mm = 0, self_max_mm = 0;
  double error_ratio = 0;
  double plain_seconds = 0, self_seconds = 0;
  int graph_vertices = 0;
  double eps_sn_mm = 50.0;
};

// Writes out/sequence.json (+ .labels.csv), out/capture, out/plain (reused when it is there),
// out/self_trained_eps<eps_sn> with results.md, results.json and motion_model.png. Throws
// InputError for bad clips.
MotionModelResult RunMotionModel(const MotionModelOptions& options);
nlohmann::json ToJson(const MotionModelResult& r);

}  // namespace umbra::experiment
