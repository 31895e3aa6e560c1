// Internal to track/: the self-trained motion model of one tracked person during a run (thesis
// 6.1, Alg. 6.1), shared by the one-person and the scene tracker. It holds the graph, the two
// reduced estimators (a quarter of the particles when the graph predicts the motion, a sixth
// when nothing moves), chooses each frame's step, learns from its result and, for a graph with
// activity labels, labels every frame (labels_raw.csv as it goes, labels.csv at the end).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "umbra/body/pose.h"
#include "umbra/estimate/estimator.h"
#include "umbra/evaluator/evaluator.h"
#include "umbra/image/mask.h"
#include "umbra/learn/activity.h"
#include "umbra/learn/prediction.h"
#include "umbra/track/tracker.h"

namespace umbra::track {

// Whether the frame's foreground `masks` changed since the last frame `change` saw (Alg. 6.1's
// no-motion test, on the whole scene).
bool ForegroundMoved(learn::ChangeDetector& change, const std::vector<image::Mask>& masks);

class MotionModelRun {
 public:
  // Loads the graph of `options.motion_model`, or starts an empty one (eps_sn
  // options.new_graph_eps_sn_mm) when no file is there; InputError for a graph of another
  // parameter set. `track_name` names the run's motion in the graph.
  MotionModelRun(const TrackOptions& options, const body::ParameterSet& set, double fps,
                 const estimate::EstimatorOptions& estimator_options,
                 const std::string& track_name);

  // Before the first frame: with activity labels, starts `folder`/labels_raw.csv.
  void Start(const std::filesystem::path& folder);

  struct Choice {
    estimate::Estimator* step = nullptr;
    learn::FrameCase frame_case = learn::FrameCase::kUnknown;
    std::int64_t extra_evaluations = 0;  // of the predicted particles (Alg. 6.1 lines 12-15)
    int winner = -1;                     // the graph vertex whose prediction scored best
  };
  // Alg. 6.1 for one frame: no motion since the last frame (`moved` false: the minimal step),
  // motion the graph predicts (the low step, from the predicted particles) or unknown motion
  // (`full`). A step taking over from `previous` gets its particles and the recent estimates
  // and errors (`poses`, `errors`: the run's so far).
  Choice Choose(bool moved, const std::vector<Eigen::VectorXd>& poses,
                const std::vector<double>& errors, const Evaluator& evaluator,
                estimate::Estimator* full, estimate::Estimator* previous);

  // After the frame: learns from its estimate, counts its case in `summary` and, with labels,
  // appends its row to labels_raw.csv.
  void Observe(int frame, const Eigen::VectorXd& estimate, const Choice& choice,
               TrackSummary& summary);

  // At the end: saves the graph to `graph_out` and, with labels, writes `folder`/labels.csv
  // (smoothed over the whole run); fills the summary's motion-model fields.
  void Finish(const std::filesystem::path& graph_out, const std::filesystem::path& folder,
              TrackSummary& summary);

 private:
  std::unique_ptr<learn::SelfTrainedModel> learned_;
  std::unique_ptr<estimate::Estimator> low_, minimal_;
  std::unique_ptr<learn::ActivityRecognizer> recognizer_;
  std::unique_ptr<std::ofstream> raw_labels_;
  std::filesystem::path raw_labels_path_;
  std::vector<learn::FrameMatch> matches_;
  std::vector<int> frames_;  // of matches_
};

}  // namespace umbra::track
