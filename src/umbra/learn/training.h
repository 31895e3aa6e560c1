// Training material for motion graphs: motion files, BVH files (retargeted onto umbra's body),
// builtin motions and folders of labelled BVH clips (the layout of cmu-labelled/: *.bvh, a clip
// table labels.csv and optionally manifest.csv; labels.h), each with its activity labels.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "umbra/learn/motion_graph.h"
#include "umbra/learn/sequence.h"

namespace umbra::learn {

struct TrainingOptions {
  double fps = 25.0;             // BVH files are retargeted at this rate
  std::string set = "tracking";  // ... onto this parameter set
  // Retargeted BVH files are kept here (and reused while the BVH file's size and the options
  // are unchanged): retargeting costs ~0.1 s a frame. Empty: no cache.
  std::filesystem::path cache;
  int threads = 0;  // clips retargeted in parallel; 0 = all cores
  std::function<void(const std::string& clip)> progress;  // called before each retargeting
};

// One clip: "builtin:NAME", an umbra motion file (.json) or a BVH file. `labels` (optional) is
// a range or frame labels file; for a BVH file its frame numbers are the file's own frames
// (they are converted to the retargeted motion's frames), else the motion's. A BVH file without
// `labels` in a folder whose labels.csv is a clip table takes its row of that table. Throws
// InputError naming the file for anything unreadable.
LabelledMotion LoadClip(const std::string& clip, const std::string& labels,
                        const TrainingOptions& options);

// Every BVH file of `dir` (sorted by name) with the labels of the clip table `dir/labels.csv`
// (clips without a row are loaded unlabelled). Throws InputError when the folder has no BVH
// file or no labels.csv.
std::vector<LabelledMotion> LoadLabelledFolder(const std::filesystem::path& dir,
                                               const TrainingOptions& options);

// The clip's labels in the form AddMotion takes.
SequenceLabels ToSequenceLabels(const LabelledMotion& clip);
GrowResult AddClip(MotionGraph& graph, const LabelledMotion& clip);

}  // namespace umbra::learn
