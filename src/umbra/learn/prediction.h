// Self-trained prediction (thesis 6.1.2, Alg. 6.1): the pieces the tracker combines.
//
//  * ChangeDetector: was there motion at all? Grey-level differences of consecutive frames
//    above eps_ad (50) counted per camera; fewer than eps_pc pixels in every camera: no motion.
//  * SelfTrainedModel: the motion history of the run's estimates, the graph query of the current
//    snippet (Alg. 6.1 lines 4-10), the successors of every match up to depth 3 re-rooted on the
//    current estimate (Eq. 6.11), and the incremental graph update of unknown motion, delayed by
//    about 2 s so that a new motion is not matched with itself at once.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <deque>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "umbra/learn/activity.h"
#include "umbra/learn/motion_graph.h"

namespace umbra::learn {

// The three cases of Alg. 6.1.
enum class FrameCase { kNoMotion, kKnown, kUnknown };
const char* FrameCaseName(FrameCase c);  // "no_motion", "known", "unknown"

class ChangeDetector {
 public:
  // eps_ad: grey-level difference; pixels_per_megapixel: eps_pc scaled with the image size
  // (the thesis used 30 pixels at 384 x 288, i.e. 271 per megapixel).
  explicit ChangeDetector(int eps_ad = 50, double pixels_per_megapixel = 271.0);
  // Offers one frame's images (8-bit grey or BGR, one per camera); returns true when the frame
  // differs from the previous one (always for the first).
  bool Moved(const std::vector<cv::Mat>& images);
  // The changed pixels of the last call, per camera.
  const std::vector<int>& changed() const { return changed_; }

 private:
  int eps_ad_;
  double per_megapixel_;
  std::vector<cv::Mat> previous_;
  std::vector<int> changed_;
};

// H_BEC of a pose (the root's 6 d.o.f.) and back.
Eigen::Isometry3d RootTransform(const body::ParameterSet& set, const Eigen::VectorXd& pose);
void SetRootTransform(const body::ParameterSet& set, const Eigen::Isometry3d& h,
                      Eigen::VectorXd& pose);
// Eq. 6.11: H'_p = H_c * H_i^-1 * H_p: the predicted pose `predicted` of a successor of the
// matched vertex pose `matched`, moved so that the relative motion from the match to the
// successor starts at the current estimate `current`.
Eigen::VectorXd Reroot(const body::ParameterSet& set, const Eigen::VectorXd& current,
                       const Eigen::VectorXd& matched, const Eigen::VectorXd& predicted);

struct PredictionOptions {
  int max_depth = 3;            // successors followed from each match (6.1.2)
  int max_predictions = 200;    // at most this many predicted poses (the nearest matches first)
  double update_delay_s = 2.0;  // new vertices become searchable after this much video
  bool learn = true;            // false: the graph stays as loaded
};

struct Prediction {
  std::vector<Eigen::VectorXd> poses;  // re-rooted, in the graph's parameter set
  std::vector<int> vertices;           // the graph vertex each pose came from
  int matches = 0;                     // vertices within eps_sn of the current snippet
  double best_distance = -1;           // of the nearest match, -1 when none
};

class SelfTrainedModel {
 public:
  // Takes the graph (possibly empty); the run becomes a new sequence named `run_name` at `fps`.
  SelfTrainedModel(MotionGraph graph, double fps, const PredictionOptions& options = {},
                   const std::string& run_name = "tracking run");

  const MotionGraph& graph() const { return graph_; }
  const PredictionOptions& options() const { return options_; }
  // Vertices waiting for their delay.
  int pending() const { return static_cast<int>(pending_.size()); }

  // Lines 4-10 of Alg. 6.1 for the next frame: the matches of the current motion history and
  // their successors up to max_depth, re-rooted on the last estimate. Empty before the first
  // estimate.
  Prediction Predict() const;
  // After a frame: the estimate joins the motion history; in the unknown case (and when it
  // moved) a vertex is queued for the graph, linked from the previous new vertex or, after known
  // motion, from `winner` (the vertex whose prediction won the last known frame). Vertices
  // whose delay has passed are added.
  void Observe(int frame, const Eigen::VectorXd& estimate, FrameCase c, int winner = -1);
  // Adds every queued vertex now (at the end of a run, before saving the graph).
  void Flush();

  // The current motion snippet (padded), for recognition; empty before the first estimate.
  std::vector<float> CurrentSnippet() const;

 private:
  struct Pending {
    int frame;
    GraphVertex vertex;
    Eigen::VectorXd pose;
    std::vector<float> snippet;
    int predecessor;  // a graph vertex id, possibly of a pending vertex (ids are given in order)
  };
  void AddDue(int frame);

  MotionGraph graph_;
  double fps_;
  PredictionOptions options_;
  int sequence_;
  JointComputer joints_;
  MotionHistory history_;
  Eigen::VectorXd last_estimate_;
  int step_ = -1;      // kept poses of the run
  int last_new_ = -1;  // id of the last vertex queued (pending or added)
  FrameCase last_case_ = FrameCase::kUnknown;
  int last_winner_ = -1;
  std::deque<Pending> pending_;
};

}  // namespace umbra::learn
