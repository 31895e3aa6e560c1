// Activity recognition experiments (thesis 6.2.3) on folders of labelled BVH clips (the layout
// of cmu-labelled/): a motion graph is built from the training clips and every test clip is
// labelled by it; the frame accuracy over labelled frames, per-class precision and recall
// (Eq. 6.12) and the confusion matrix are reported, with and without HMM smoothing.
//   train/test    the graph from every clip of --train, tested on every clip of --test
//   leave-one-out each clip of --train tested on a graph of all the others (clips whose classes
//                 no other clip has are left out: they cannot be recognised)
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "umbra/learn/activity.h"
#include "umbra/learn/label_metrics.h"

namespace umbra::experiment {

struct ActivitiesOptions {
  std::filesystem::path train, test;  // test empty: leave-one-out over train
  std::filesystem::path out;
  std::filesystem::path cache;  // retargeted clips; empty: out/motions
  double fps = 25;
  double radius_factor = 3;  // in eps_sn
  double eps_sn_mm = 50;
  int threads = 0;
  std::function<void(const std::string&)> progress;
};

struct ClipResult {
  std::string clip;
  std::vector<std::string> classes;  // the clip's true classes
  int frames = 0;                    // labelled frames
  double accuracy = 0, accuracy_raw = 0;
  int graph_vertices = 0;
};

struct ActivitiesResult {
  std::string mode;  // "train/test" or "leave-one-out"
  std::vector<ClipResult> clips;
  // Clips left out: (leave-one-out) with a class no other clip has, (train/test) with no class
  // the training clips have.
  std::vector<std::string> skipped;
  std::map<std::string, int> excluded;  // test frames per class the training clips lack
  learn::LabelEvaluation smoothed, raw;
};

// Runs the experiment, writes out/results.md, out/results.json, out/confusion.png,
// out/confusion_raw.png and each test clip's labels (out/labels/<clip>.csv, with the truth in
// out/truth/<clip>.csv). Throws InputError for unreadable folders.
ActivitiesResult RunActivities(const ActivitiesOptions& options);
nlohmann::json ToJson(const ActivitiesResult& r);

}  // namespace umbra::experiment
