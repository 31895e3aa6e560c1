#include "umbra/learn/prediction.h"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <set>

#include "umbra/body/kinematics.h"
#include "umbra/learn/root_index.h"
#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::learn {

const char* FrameCaseName(FrameCase c) {
  switch (c) {
    case FrameCase::kNoMotion:
      return "no_motion";
    case FrameCase::kKnown:
      return "known";
    case FrameCase::kUnknown:
      return "unknown";
  }
  return "?";
}

ChangeDetector::ChangeDetector(int eps_ad, double pixels_per_megapixel)
    : eps_ad_(eps_ad), per_megapixel_(pixels_per_megapixel) {}

bool ChangeDetector::Moved(const std::vector<cv::Mat>& images) {
  std::vector<cv::Mat> grey(images.size());
  for (size_t c = 0; c < images.size(); ++c) {
    if (images[c].channels() == 3)
      cv::cvtColor(images[c], grey[c], cv::COLOR_BGR2GRAY);
    else
      grey[c] = images[c].clone();
  }
  const bool first = previous_.size() != grey.size();
  changed_.assign(grey.size(), 0);
  bool moved = first;
  for (size_t c = 0; c < grey.size() && !first; ++c) {
    UMBRA_CHECK(grey[c].size() == previous_[c].size(), "camera image size changed");
    cv::Mat diff;
    cv::absdiff(grey[c], previous_[c], diff);
    changed_[c] = cv::countNonZero(diff > eps_ad_);
    const double eps_pc = per_megapixel_ * grey[c].total() / 1e6;
    if (changed_[c] >= eps_pc) moved = true;
  }
  previous_ = std::move(grey);
  return moved;
}

Eigen::Isometry3d RootTransform(const body::ParameterSet& set, const Eigen::VectorXd& pose) {
  const RootIndex root = RootIndexOf(set);
  Eigen::Isometry3d h = Eigen::Isometry3d::Identity();
  h.linear() = body::PelvisBaseOrientation() *
               math::EulerTnbToMatrix({pose[root.r[0]], pose[root.r[1]], pose[root.r[2]]});
  h.translation() = Eigen::Vector3d(pose[root.t[0]], pose[root.t[1]], pose[root.t[2]]);
  return h;
}

void SetRootTransform(const body::ParameterSet& set, const Eigen::Isometry3d& h,
                      Eigen::VectorXd& pose) {
  const RootIndex root = RootIndexOf(set);
  const Eigen::Vector3d r =
      math::MatrixToEulerTnb(body::PelvisBaseOrientation().transpose() * h.linear());
  for (int a = 0; a < 3; ++a) {
    pose[root.r[a]] = r[a];
    pose[root.t[a]] = h.translation()[a];
  }
}

Eigen::VectorXd Reroot(const body::ParameterSet& set, const Eigen::VectorXd& current,
                       const Eigen::VectorXd& matched, const Eigen::VectorXd& predicted) {
  // Eq. 6.11.
  const Eigen::Isometry3d h = RootTransform(set, current) * RootTransform(set, matched).inverse() *
                              RootTransform(set, predicted);
  Eigen::VectorXd out = predicted;
  SetRootTransform(set, h, out);
  return out;
}

SelfTrainedModel::SelfTrainedModel(MotionGraph graph, double fps, const PredictionOptions& options,
                                   const std::string& run_name)
    : graph_(std::move(graph)),
      fps_(fps),
      options_(options),
      joints_(graph_.set()),
      history_(graph_.settings().snippet_length, graph_.settings().min_step_mm) {
  sequence_ = graph_.AddSequence({run_name, fps, 0, 0});
}

Prediction SelfTrainedModel::Predict() const {
  Prediction p;
  if (history_.empty() || graph_.empty()) return p;
  const std::vector<float> snippet = history_.Snippet();
  std::vector<Neighbour> matches = graph_.Near(snippet.data(), graph_.settings().eps_sn_mm);
  p.matches = static_cast<int>(matches.size());
  std::stable_sort(matches.begin(), matches.end(),
                   [](const Neighbour& a, const Neighbour& b) { return a.distance < b.distance; });
  if (!matches.empty()) p.best_distance = matches.front().distance;
  std::set<int> seen;
  const body::ParameterSet& set = graph_.set();
  for (const Neighbour& m : matches) {
    // The match itself and its successors up to max_depth (breadth first).
    std::vector<int> level = {m.index};
    for (int depth = 0; depth <= options_.max_depth && !level.empty(); ++depth) {
      std::vector<int> next;
      for (int v : level) {
        if (!seen.insert(v).second) continue;
        if (static_cast<int>(p.poses.size()) >= options_.max_predictions) return p;
        p.poses.push_back(Reroot(set, last_estimate_, graph_.pose(m.index), graph_.pose(v)));
        p.vertices.push_back(v);
        for (int s : graph_.successors(v)) next.push_back(s);
      }
      level = std::move(next);
    }
  }
  return p;
}

void SelfTrainedModel::Observe(int frame, const Eigen::VectorXd& estimate, FrameCase c,
                               int winner) {
  UMBRA_CHECK(estimate.size() == graph_.set().size(), "estimate of another parameter set");
  last_estimate_ = estimate;
  const bool kept = history_.Add(joints_.Compute(estimate));
  if (kept) ++step_;
  GraphSequence& seq = graph_.sequence(sequence_);
  if (seq.frames == 0) seq.first_frame = frame;
  seq.frames = frame - seq.first_frame + 1;
  if (c == FrameCase::kKnown) {
    last_winner_ = winner;
    last_case_ = c;
  } else if (c == FrameCase::kUnknown) {
    if (options_.learn && kept && history_.full()) {
      const int predecessor =
          last_case_ == FrameCase::kKnown && last_winner_ >= 0 ? last_winner_ : last_new_;
      const int id = graph_.size() + static_cast<int>(pending_.size());
      pending_.push_back(
          {frame, {sequence_, frame, step_}, estimate, history_.Snippet(), predecessor});
      last_new_ = id;
    }
    last_case_ = c;
  }
  AddDue(frame);
}

void SelfTrainedModel::AddDue(int frame) {
  const int delay = static_cast<int>(std::lround(options_.update_delay_s * fps_));
  while (!pending_.empty() && pending_.front().frame <= frame - delay) {
    const Pending& p = pending_.front();
    const int v = graph_.AddVertex(p.vertex, p.pose, p.snippet.data(), p.predecessor);
    graph_.LinkTemporalNeighbours(v);
    pending_.pop_front();
  }
}

void SelfTrainedModel::Flush() { AddDue(std::numeric_limits<int>::max() / 2); }

std::vector<float> SelfTrainedModel::CurrentSnippet() const {
  if (history_.empty()) return {};
  return history_.Snippet();
}

}  // namespace umbra::learn
