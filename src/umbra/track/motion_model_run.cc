#include "umbra/track/motion_model_run.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "umbra/estimate/weights.h"
#include "umbra/util/error.h"

namespace umbra::track {
namespace {

namespace fs = std::filesystem;

// The particle set of Alg. 6.1 lines 12-15: the current estimate and the predicted poses,
// weighted by the observation (Eq. 4.27, sharpened by Eq. 4.29 with beta = 8).
estimate::ParticleSet PredictedParticles(const Eigen::VectorXd& current,
                                         const std::vector<Eigen::VectorXd>& predicted,
                                         const Evaluator& evaluator) {
  const int n = 1 + static_cast<int>(predicted.size());
  estimate::ParticleSet p;
  p.Resize(static_cast<int>(current.size()), n);
  p.states().col(0) = current;
  for (int i = 1; i < n; ++i) p.states().col(i) = predicted[i - 1];
  body::PartMask all;
  all.set();
  std::vector<double> errors(n);
  tbb::parallel_for(0, n, [&](int i) {
    thread_local std::unique_ptr<Evaluator::Scratch> scratch;
    thread_local const Evaluator* owner = nullptr;
    if (!scratch || owner != &evaluator) scratch = evaluator.NewScratch(), owner = &evaluator;
    errors[i] = evaluator.Error(p.states().col(i), all, *scratch);
  });
  for (int i = 0; i < n; ++i) p.errors()[i] = errors[i];
  Eigen::VectorXd w = estimate::ErrorWeights(p.errors());
  estimate::WeightFunction::Power(8.0).Apply(w);
  if (!(w.sum() > 0)) w.setOnes();
  estimate::NormalizeSum(w);
  p.weights() = w;
  return p;
}

// The recent errors a step taking over gets ([retry]'s history: the last 40 frames).
std::vector<double> RecentErrors(const std::vector<double>& errors) {
  return std::vector<double>(errors.end() - std::min<size_t>(40, errors.size()), errors.end());
}

}  // namespace

MotionModelRun::MotionModelRun(const TrackOptions& options, const body::ParameterSet& set,
                               double fps, const estimate::EstimatorOptions& estimator_options,
                               const std::string& track_name) {
  learn::GraphSettings g;
  g.set = options.set;
  g.eps_sn_mm = options.new_graph_eps_sn_mm;
  learn::MotionGraph graph = fs::exists(options.motion_model)
                                 ? learn::MotionGraph::Load(options.motion_model)
                                 : learn::MotionGraph(g);
  if (graph.settings().set != options.set)
    throw InputError(options.motion_model, "header key parameter_set",
                     "the graph's set is " + graph.settings().set + ", the run's " + options.set);
  learn::PredictionOptions p;
  p.learn = options.learn;
  p.update_delay_s = options.update_delay_s;
  learned_ = std::make_unique<learn::SelfTrainedModel>(std::move(graph), fps, p, track_name);
  auto reduced = estimator_options;
  reduced.particle_scale = 0.25;  // a quarter of the particles and of the variance (6.2)
  reduced.sigma_scale = 0.5;
  low_ = estimate::MakeEstimator(options.strategy, set, fps, reduced);
  reduced.particle_scale = 1.0 / 6;  // a sixth when nothing moves (6.1.2)
  reduced.sigma_scale = std::sqrt(1.0 / 6);
  minimal_ = estimate::MakeEstimator(options.strategy, set, fps, reduced);
}

void MotionModelRun::Start(const fs::path& folder) {
  if (!learned_->graph().has_labels()) return;
  // labels_raw.csv grows by one flushed row per frame, as joints.csv and stats.csv do. A run
  // with a motion model is never resumed, so it always starts afresh like theirs on a fresh run;
  // labels.csv, the smoothed result, is written whole and atomically at the end.
  recognizer_ = std::make_unique<learn::ActivityRecognizer>(learned_->graph());
  raw_labels_path_ = folder / "labels_raw.csv";
  raw_labels_ = std::make_unique<std::ofstream>(raw_labels_path_, std::ios::trunc);
  *raw_labels_ << "frame";
  for (const auto& t : learned_->graph().tracks()) *raw_labels_ << "," << t.name;
  *raw_labels_ << "\n";
  raw_labels_->flush();
  if (!*raw_labels_) throw InputError(raw_labels_path_.string(), "", "cannot open for writing");
}

bool ForegroundMoved(learn::ChangeDetector& change, const std::vector<image::Mask>& masks) {
  std::vector<cv::Mat> images;
  for (const auto& m : masks) images.push_back(m.ToMat());
  return change.Moved(images);
}

MotionModelRun::Choice MotionModelRun::Choose(bool moved, const std::vector<Eigen::VectorXd>& poses,
                                              const std::vector<double>& errors,
                                              const Evaluator& evaluator, estimate::Estimator* full,
                                              estimate::Estimator* previous) {
  Choice c;
  c.step = full;
  learn::Prediction prediction;
  if (moved || poses.empty()) prediction = learned_->Predict();
  if (!moved && !poses.empty()) {
    c.frame_case = learn::FrameCase::kNoMotion;
    c.step = minimal_.get();
  } else if (!prediction.poses.empty()) {
    c.frame_case = learn::FrameCase::kKnown;
    c.step = low_.get();
  }
  if (c.step == previous && c.frame_case != learn::FrameCase::kKnown) return c;
  // The estimators share one particle set and the recent estimates.
  if (c.frame_case == learn::FrameCase::kKnown) {
    estimate::ParticleSet p = PredictedParticles(poses.back(), prediction.poses, evaluator);
    c.extra_evaluations = p.size();
    int best = 1;
    for (int i = 2; i < p.size(); ++i)
      if (p.weights()[i] > p.weights()[best]) best = i;
    c.winner = prediction.vertices[best - 1];
    c.step->SetParticles(std::move(p));
    // The predictions carry the motion: no velocity prediction on top of them.
    c.step->SetHistory({poses.back()});
  } else {
    c.step->SetParticles(previous->particles());
    c.step->SetHistory(
        std::vector<Eigen::VectorXd>(poses.end() - std::min<size_t>(2, poses.size()), poses.end()));
  }
  c.step->SetErrorHistory(RecentErrors(errors));
  return c;
}

void MotionModelRun::Observe(int frame, const Eigen::VectorXd& estimate, const Choice& choice,
                             TrackSummary& summary) {
  learned_->Observe(frame, estimate, choice.frame_case, choice.winner);
  switch (choice.frame_case) {
    case learn::FrameCase::kNoMotion:
      ++summary.no_motion_frames;
      break;
    case learn::FrameCase::kKnown:
      ++summary.known_frames;
      break;
    case learn::FrameCase::kUnknown:
      ++summary.unknown_frames;
      break;
  }
  if (!recognizer_) return;
  matches_.push_back(recognizer_->Match(learned_->CurrentSnippet().data()));
  frames_.push_back(frame);
  const std::vector<int> labels = recognizer_->Classify(matches_.back());
  *raw_labels_ << frame;
  for (size_t t = 0; t < labels.size(); ++t)
    *raw_labels_ << ","
                 << (labels[t] < 0 ? std::string(learn::kUnknownLabel)
                                   : learned_->graph().tracks()[t].classes[labels[t]]);
  *raw_labels_ << "\n";
  raw_labels_->flush();
  if (!*raw_labels_) throw InputError(raw_labels_path_.string(), "", "write failed (disk full?)");
}

void MotionModelRun::Finish(const fs::path& graph_out, const fs::path& folder,
                            TrackSummary& summary) {
  learned_->Flush();
  learned_->graph().Save(graph_out);
  summary.motion_model = true;
  summary.graph_vertices += learned_->graph().size();
  if (!recognizer_) return;
  // HMM smoothing over the whole run (activity.h).
  learn::FrameLabels labels;
  for (const auto& t : learned_->graph().tracks()) labels.tracks.push_back(t.name);
  labels.labels.assign(labels.tracks.size(), {});
  labels.frames = frames_;
  for (size_t t = 0; t < labels.tracks.size(); ++t)
    for (int c : recognizer_->Smooth(static_cast<int>(t), matches_))
      labels.labels[t].push_back(c < 0 ? std::string(learn::kUnknownLabel)
                                       : learned_->graph().tracks()[t].classes[c]);
  learn::WriteFrameLabels(folder / "labels.csv", labels);
  summary.labels = true;
}

}  // namespace umbra::track
