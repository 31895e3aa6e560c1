// Scores of a labelling against a truth (thesis 6.2.3): per-class precision and recall
// (Eq. 6.12), the overall frame accuracy and the confusion matrix, as a table and an image.
// Only frames the truth labels are counted; an estimate of "unknown" (or a missing frame) is a
// false negative of the true class and no class's false positive.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "umbra/learn/labels.h"

namespace umbra::learn {

struct ClassScore {
  std::string label;
  int truth_frames = 0;  // TP + FN
  int detections = 0;    // TP + FP
  int tp = 0, fp = 0, fn = 0;
  double precision() const { return detections > 0 ? double(tp) / detections : 0.0; }
  double recall() const { return truth_frames > 0 ? double(tp) / truth_frames : 0.0; }
};

struct LabelEvaluation {
  std::string track;
  int frames = 0;   // frames the truth labels
  int correct = 0;  // of those, estimated right
  double accuracy() const { return frames > 0 ? double(correct) / frames : 0.0; }
  // Rows: true classes; columns: the same classes, then "unknown" (estimates outside the true
  // classes are listed after them, before "unknown").
  std::vector<std::string> rows, columns;
  Eigen::MatrixXi confusion;
  std::vector<ClassScore> classes;  // one per row
};

// Frame-aligned label lists ("" in the truth: not counted).
LabelEvaluation EvaluateLabels(const std::vector<std::string>& truth,
                               const std::vector<std::string>& estimate,
                               const std::string& track = kDefaultTrack);
// Matches frames by number; tracks by name. Throws InputError naming `estimate_source` when the
// estimate lacks the track.
LabelEvaluation EvaluateFrameLabels(const FrameLabels& truth, const FrameLabels& estimate,
                                    const std::string& track, const std::string& estimate_source);

// The confusion matrix as a markdown table (counts and row percentages) and the per-class
// precision / recall table.
std::string ConfusionTable(const LabelEvaluation& e);
std::string ScoreTable(const LabelEvaluation& e);
nlohmann::json ToJson(const LabelEvaluation& e);
// The confusion matrix as a PNG: row-normalised shades, counts in the cells.
void WriteConfusionImage(const LabelEvaluation& e, const std::filesystem::path& path);

}  // namespace umbra::learn
