#include "umbra/learn/activity.h"

#include <cmath>
#include <limits>

#include "umbra/util/error.h"

namespace umbra::learn {

ActivityRecognizer::ActivityRecognizer(const MotionGraph& graph, const RecognitionOptions& options)
    : graph_(&graph),
      options_(options),
      radius_(options.radius_factor * graph.settings().eps_sn_mm) {
  for (int t = 0; t < static_cast<int>(graph.tracks().size()); ++t) {
    const int k = static_cast<int>(graph.tracks()[t].classes.size());
    // Counts along successor edges, one pseudo-count per pair.
    Eigen::MatrixXd counts = Eigen::MatrixXd::Ones(k, k);
    for (int v = 0; v < graph.size(); ++v) {
      const int a = graph.label(v, t);
      if (a < 0) continue;
      for (int s : graph.successors(v)) {
        const int b = graph.label(s, t);
        if (b >= 0) counts(a, b) += 1;
      }
    }
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(k + 1, k + 1);
    const double pu = options.unknown_probability;
    for (int a = 0; a < k; ++a) {
      m.row(a).head(k) = (1 - pu) * counts.row(a) / counts.row(a).sum();
      m(a, k) = pu;
    }
    // From "unknown": stay as long as a class typically does, else to any class alike.
    const double stay = k > 0 ? m.topLeftCorner(k, k).diagonal().mean() / (1 - pu) : 1.0;
    m(k, k) = stay;
    for (int b = 0; b < k; ++b) m(k, b) = (1 - stay) / k;
    transitions_.push_back(m);
  }
}

FrameMatch ActivityRecognizer::Match(const float* snippet) const {
  FrameMatch m;
  const int tracks = static_cast<int>(graph_->tracks().size());
  m.class_distance.resize(tracks);
  for (int t = 0; t < tracks; ++t)
    m.class_distance[t].assign(graph_->tracks()[t].classes.size(),
                               std::numeric_limits<double>::infinity());
  for (const Neighbour& n : graph_->Near(snippet, radius_)) {
    if (m.best_vertex < 0 || n.distance < m.best_distance) {
      m.best_vertex = n.index;
      m.best_distance = n.distance;
    }
    for (int t = 0; t < tracks; ++t) {
      const int c = graph_->label(n.index, t);
      if (c >= 0) m.class_distance[t][c] = std::min(m.class_distance[t][c], n.distance);
    }
  }
  return m;
}

std::vector<int> ActivityRecognizer::Classify(const FrameMatch& match) const {
  std::vector<int> out;
  for (const auto& distances : match.class_distance) {
    int best = -1;
    for (size_t c = 0; c < distances.size(); ++c)
      if (std::isfinite(distances[c]) && (best < 0 || distances[c] < distances[best]))
        best = static_cast<int>(c);
    out.push_back(best);
  }
  return out;
}

std::vector<int> ActivityRecognizer::Smooth(int track,
                                            const std::vector<FrameMatch>& matches) const {
  const int n = static_cast<int>(matches.size());
  const int k = static_cast<int>(graph_->tracks()[track].classes.size());
  const int states = k + 1;  // the last is "unknown"
  if (n == 0) return {};
  const double sigma = options_.sigma_factor * graph_->settings().eps_sn_mm;
  const Eigen::MatrixXd log_a = transitions_[track].array().log();
  auto emission = [&](const FrameMatch& m, int s) {
    double d = 2 * radius_;
    if (s == k)
      d = radius_;
    else if (std::isfinite(m.class_distance[track][s]))
      d = m.class_distance[track][s];
    return -0.5 * (d / sigma) * (d / sigma);
  };
  std::vector<double> score(states), next(states);
  std::vector<std::vector<int>> back(n, std::vector<int>(states, 0));
  for (int s = 0; s < states; ++s) score[s] = -std::log(double(states)) + emission(matches[0], s);
  for (int f = 1; f < n; ++f) {
    for (int s = 0; s < states; ++s) {
      int arg = 0;
      double best = -std::numeric_limits<double>::infinity();
      for (int p = 0; p < states; ++p) {
        const double v = score[p] + log_a(p, s);
        if (v > best) best = v, arg = p;
      }
      next[s] = best + emission(matches[f], s);
      back[f][s] = arg;
    }
    score.swap(next);
  }
  std::vector<int> path(n);
  int s = 0;
  for (int q = 1; q < states; ++q)
    if (score[q] > score[s]) s = q;
  for (int f = n - 1; f >= 0; --f) {
    path[f] = s == k ? -1 : s;
    if (f > 0) s = back[f][s];
  }
  return path;
}

Recognition RecognizeMotion(const MotionGraph& graph, const io::Motion& motion,
                            const RecognitionOptions& options) {
  if (!graph.has_labels())
    throw InputError("--graph", "", "the motion graph carries no activity labels");
  const ActivityRecognizer recognizer(graph, options);
  const JointComputer joints(graph.set());
  MotionHistory history(graph.settings().snippet_length, graph.settings().min_step_mm);
  std::vector<FrameMatch> matches;
  Recognition r;
  for (int f = 0; f < motion.num_frames(); ++f) {
    const Eigen::VectorXd pose = motion.set->ConvertTo(motion.poses[f], graph.set());
    // A pose that did not move keeps the previous frame's match.
    if (history.Add(joints.Compute(pose)) || matches.empty())
      matches.push_back(recognizer.Match(history.Snippet().data()));
    else
      matches.push_back(matches.back());
    r.best_distance.push_back(matches.back().best_distance);
  }
  const int tracks = static_cast<int>(graph.tracks().size());
  for (FrameLabels* l : {&r.labels, &r.raw}) {
    for (const auto& t : graph.tracks()) l->tracks.push_back(t.name);
    for (int f = 0; f < motion.num_frames(); ++f) l->frames.push_back(motion.first_frame + f);
    l->labels.assign(tracks, {});
  }
  auto name = [&](int t, int c) {
    return c < 0 ? std::string(kUnknownLabel) : graph.tracks()[t].classes[c];
  };
  for (int t = 0; t < tracks; ++t) {
    for (const auto& m : matches) r.raw.labels[t].push_back(name(t, recognizer.Classify(m)[t]));
    if (options.smooth) {
      for (int c : recognizer.Smooth(t, matches)) r.labels.labels[t].push_back(name(t, c));
    } else {
      r.labels.labels[t] = r.raw.labels[t];
    }
  }
  return r;
}

}  // namespace umbra::learn
