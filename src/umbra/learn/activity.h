// Activity recognition on a labelled motion graph (thesis 6.1.3).
//
// Each frame's motion snippet is matched against the graph; the label of the best-matching
// labelled vertex is the frame's label when it lies within radius_factor * eps_sn (3 eps_sn: the
// thesis's looser threshold for recognition), else "unknown". Each label track is recognised on
// its own.
//
// Beyond the thesis (which proposes it as future work), the label sequence can be smoothed by a
// hidden Markov model whose states are the track's classes plus "unknown": the transition
// probabilities are counted along the graph's successor edges (a successor edge from a vertex
// labelled a to one labelled b is one a -> b transition; one pseudo-count per pair), the
// emission log-likelihood of class c is -d_c^2 / (2 sigma^2) with d_c the distance of the best
// vertex of class c (classes without a vertex within the radius count at twice the radius;
// "unknown" at the radius), and the Viterbi path is the smoothed labelling.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "umbra/io/motion_file.h"
#include "umbra/learn/labels.h"
#include "umbra/learn/motion_graph.h"

namespace umbra::learn {

struct RecognitionOptions {
  double radius_factor = 3.0;  // match radius in units of eps_sn
  bool smooth = true;          // HMM smoothing
  double sigma_factor = 1.0;   // emission sigma in units of eps_sn
  // Probability of entering "unknown" from a class per step (the rest follows the graph).
  double unknown_probability = 0.01;
};

// What one frame's snippet matched.
struct FrameMatch {
  int best_vertex = -1;  // nearest vertex within the radius, -1 when none
  double best_distance = -1;
  // Per track and class: the distance of the nearest vertex of that class within the radius,
  // +infinity when none.
  std::vector<std::vector<double>> class_distance;
};

class ActivityRecognizer {
 public:
  ActivityRecognizer(const MotionGraph& graph, const RecognitionOptions& options = {});

  const MotionGraph& graph() const { return *graph_; }
  double radius_mm() const { return radius_; }
  FrameMatch Match(const float* snippet) const;
  // The nearest-neighbour label of every track (class index, -1 = unknown).
  std::vector<int> Classify(const FrameMatch& match) const;
  // Transition matrix of a track's HMM (rows: from, columns: to; the last state is "unknown").
  const Eigen::MatrixXd& Transitions(int track) const { return transitions_[track]; }
  // Viterbi path over the frames' matches (class index per frame, -1 = unknown).
  std::vector<int> Smooth(int track, const std::vector<FrameMatch>& matches) const;

 private:
  const MotionGraph* graph_;
  RecognitionOptions options_;
  double radius_;
  std::vector<Eigen::MatrixXd> transitions_;
};

struct Recognition {
  FrameLabels labels;                 // smoothed (or the raw labels when options.smooth is false)
  FrameLabels raw;                    // nearest-neighbour labels
  std::vector<double> best_distance;  // per frame, -1 when no vertex within the radius
};

// Labels every frame of a motion: the motion history (2 cm filter, snippet_length poses,
// padded at the start) is matched after each frame. Throws InputError (source "--graph") when
// the graph carries no labels.
Recognition RecognizeMotion(const MotionGraph& graph, const io::Motion& motion,
                            const RecognitionOptions& options = {});

}  // namespace umbra::learn
