#include "umbra/track/tracker.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "umbra/body/kinematics.h"
#include "umbra/body/shape_space.h"
#include "umbra/export/overlay.h"
#include "umbra/image/mask.h"
#include "umbra/initialize/initializer.h"
#include "umbra/io/capture_digest.h"
#include "umbra/io/joint_track.h"
#include "umbra/io/motion_file.h"
#include "umbra/io/retarget.h"
#include "umbra/io/run_files.h"
#include "umbra/io/trc.h"
#include "umbra/learn/prediction.h"
#include "umbra/observe/foreground.h"
#include "umbra/observe/silhouette_error.h"
#include "umbra/track/motion_model_run.h"
#include "umbra/track/offline.h"
#include "umbra/track/scene_tracker.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::track {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

}  // namespace

nlohmann::json RunSettings(const io::Capture& capture, const TrackOptions& o, int start, int count,
                           const std::vector<std::string>& cameras) {
  Json j;
  j["capture"] = fs::absolute(capture.root).lexically_normal().string();
  j[io::kCaptureDigestKey] = io::CaptureDigest(capture, start, count);
  j["strategy"] = o.strategy;
  j["set"] = o.set;
  j["cameras"] = cameras;
  j["start"] = start;
  j["frames"] = count;
  j["seed"] = o.seed;
  j["budget"] = o.budget;
  j["thesis_only"] = o.thesis_only;
  j["detail_px"] = o.detail_px;
  j["segmentation"] = o.segmentation;
  if (o.coarse_layers >= 0) j["coarse_layers"] = o.coarse_layers;
  if (o.retries.has_value()) j["retries"] = *o.retries;  // only when given: older runs resume
  if (!o.motion_model.empty()) {
    j["motion_model"] = o.motion_model;
    j["learn"] = o.learn;
    j["update_delay_s"] = o.update_delay_s;
    j["new_graph_eps_sn_mm"] = o.new_graph_eps_sn_mm;
  }
  return j;
}

FrameRange ResolveFrameRange(const io::Capture& capture, const TrackOptions& options) {
  const int start = options.start < 0 ? capture.first_frame : options.start;
  const int end_of_capture = capture.first_frame + capture.frame_count;
  if (start < capture.first_frame || start >= end_of_capture)
    throw InputError("--start", "",
                     "frame " + std::to_string(start) + " is outside the capture's frames " +
                         std::to_string(capture.first_frame) + ".." +
                         std::to_string(end_of_capture - 1));
  const int count = options.frames < 0 ? end_of_capture - start
                                       : std::min(options.frames, end_of_capture - start);
  if (count <= 0) throw InputError("--frames", "", "expected at least one frame");
  return {start, count};
}

void RestoreEstimator(const io::Checkpoint& checkpoint,
                      const std::vector<Eigen::VectorXd>& estimates,
                      const std::vector<double>& errors, estimate::Estimator& estimator) {
  estimate::ParticleSet particles;
  particles.Resize(static_cast<int>(checkpoint.states.rows()),
                   static_cast<int>(checkpoint.states.cols()));
  particles.states() = checkpoint.states;
  particles.weights() = checkpoint.weights;
  particles.errors() = checkpoint.errors;
  estimator.SetParticles(std::move(particles));
  estimator.SetHistory(estimates);
  estimator.SetErrorHistory(errors);
}

TrackSummary Track(const io::Capture& capture, const fs::path& out, const TrackOptions& options,
                   const std::function<void(const FrameReport&)>& progress) {
  // Several people, the colour term or the environment layers: the scene tracker (chapter 5).
  if (UsesSceneTracker(capture, options)) {
    if (options.offline)
      throw InputError("--offline", "",
                       "works for one person without --appearance or --layers so far");
    return TrackScene(capture, out, options, progress);
  }
  if (options.offline) return TrackOffline(capture, out, options, progress);
  return TrackPass(capture, out, options, PassOptions{}, progress);
}

TrackSummary TrackPass(const io::Capture& capture, const fs::path& out, const TrackOptions& options,
                       const PassOptions& pass,
                       const std::function<void(const FrameReport&)>& progress) {
  // --- Everything that can be refused is checked before any work starts.
  // A subject without an initial pose or shape is initialised first (TrackOptions::initialize).
  const bool given_start = pass.initial_pose.has_value();
  UMBRA_CHECK(given_start == pass.shape.has_value(), "TrackPass: a start pose needs a shape");
  const bool initialize = !given_start && options.initialize &&
                          (capture.subjects.empty() || capture.subjects[0].initial_set.empty() ||
                           !capture.subjects[0].shape);
  io::ValidateOptions validate;
  validate.cameras = options.cameras;
  validate.require_initial_pose = !initialize && !given_start;
  io::ValidateCapture(capture, validate);
  const body::ParameterSet& set = body::ParameterSet::Get(options.set);
  if (!initialize && !given_start && (capture.subjects.empty() || !capture.subjects[0].shape))
    throw InputError(capture.Resolve("capture.toml").string(), "key subjects",
                     "no subject shape to track");
  Eigen::VectorXd pose;
  body::Shape shape;
  if (given_start) {
    UMBRA_CHECK(pass.initial_pose->size() == set.size(), "TrackPass: start pose of another set");
    pose = *pass.initial_pose;
    shape = *pass.shape;
  } else if (!initialize) {
    const io::CaptureSubject& subject = capture.subjects[0];
    const body::ParameterSet& initial_set =
        body::ParameterSet::Get(subject.initial_set, "subjects.initial_pose.set");
    if (subject.initial_values.size() != initial_set.size())
      throw InputError(capture.Resolve("capture.toml").string(), "key subjects.initial_pose",
                       "expected " + std::to_string(initial_set.size()) + " values");
    pose = initial_set.ConvertTo(io::PoseFromFileUnits(initial_set, subject.initial_values), set);
    set.Clamp(pose);
    shape = *subject.shape;
  }

  std::vector<std::string> names = options.cameras;
  if (names.empty())
    for (const auto& c : capture.cameras) names.push_back(c.name);
  std::vector<int> camera_index;
  for (const auto& n : names) camera_index.push_back(capture.FindCamera(n));
  const camera::Rig rig = capture.rig.Subset(names, "--cameras");
  // The foreground: binary images, silhouettes, or a background model per camera (trained
  // here, before any tracking).
  observe::ForegroundSource foreground(capture, camera_index, options.segmentation);

  const auto [start, count] = ResolveFrameRange(capture, options);
  // The frames in the order this pass runs them, and the last one (the checkpoint's frame after
  // the whole pass).
  const bool backward = pass.backward;
  auto frame_at = [&](int k) { return backward ? start + count - 1 - k : start + k; };
  const bool reseeding = !pass.reference_errors.empty();
  UMBRA_CHECK(!reseeding || (static_cast<int>(pass.reference_errors.size()) == count &&
                             static_cast<int>(pass.reference_poses.size()) == count),
              "TrackPass: the reference must hold every frame of the run");
  auto estimator_options = estimate::EstimatorOptions{};
  estimator_options.budget = options.budget;
  estimator_options.thesis_only = options.thesis_only;
  if (options.coarse_layers >= 0) estimator_options.coarse_layers = options.coarse_layers;
  estimator_options.retries = options.retries.value_or(true);
  auto estimator = estimate::MakeEstimator(options.strategy, set, capture.fps, estimator_options);

  // The self-trained motion model (Alg. 6.1).
  std::unique_ptr<MotionModelRun> learned;
  if (!options.motion_model.empty()) {
    if (options.resume)
      throw InputError("--resume", "", "a run with --motion-model cannot be resumed");
    learned = std::make_unique<MotionModelRun>(options, set, capture.fps, estimator_options,
                                               fs::path(out).filename().string());
  }

  fs::create_directories(out);
  Json settings = RunSettings(capture, options, start, count, names);
  if (initialize) settings["initialize"] = true;  // only then, so older runs still resume
  if (backward) settings["pass"] = "backward";
  TrackSummary summary;
  if (initialize) {
    // The initialisation of an earlier, interrupted run is kept: the checkpoint's particles were
    // drawn with its shape.
    const fs::path init_file = out / "init.json";
    const bool resuming = options.resume && fs::exists(out / "checkpoint.bin");
    if (resuming && fs::exists(init_file)) {
      const io::Motion init = io::ReadMotion(init_file);
      shape = init.shape;
      pose = init.set->ConvertTo(init.poses.at(0), set);
    } else {
      initialize::InitOptions o;
      o.cameras = names;
      o.frame = start;
      o.seed = options.seed;
      o.threads = options.threads;
      o.segmentation = options.segmentation;
      o.detail_px = options.detail_px;
      const initialize::InitResult r = initialize::Initialize(capture, o);
      io::Motion init;
      init.set = &body::ParameterSet::Tracking();
      init.fps = capture.fps;
      init.first_frame = start;
      init.shape = r.shape;
      init.poses = {r.pose};
      io::WriteMotion(init_file, init);  // atomically: a resume reads it back
      shape = r.shape;
      pose = body::ParameterSet::Tracking().ConvertTo(r.pose, set);
      summary.init_seconds = r.seconds;
      summary.init_mean_iou = r.mean_iou;
    }
    set.Clamp(pose);
    summary.initialized = true;
    summary.init_stature_mm = body::NullPoseStature(body::BodyModel(shape));
  }
  io::Motion motion;
  motion.set = &set;
  motion.fps = capture.fps;
  motion.first_frame = start;
  motion.shape = shape;
  int done = 0;                // frames of this pass finished (frame_at(done) is the next)
  std::vector<double> errors;  // FrameResult::estimate_error per finished frame
  summary.out = out;
  if (options.resume && fs::exists(out / "checkpoint.bin")) {
    // The checkpoint first: a scene run's (several subjects, --appearance or --layers) says so.
    const io::Checkpoint c = io::ReadCheckpoint(out / "checkpoint.bin");
    io::CheckSameRunSettings(out / "run.json", io::ReadRunSettings(out / "run.json"), settings);
    if (c.states.rows() != set.size())
      throw InputError((out / "checkpoint.bin").string(), "", "dimension does not match the set");
    const int finished = backward ? start + count - c.frame : c.frame - start + 1;
    if (finished <= 0 || finished > count)
      throw InputError((out / "checkpoint.bin").string(), "",
                       "holds frame " + std::to_string(c.frame) + ", outside the run's frames " +
                           std::to_string(start) + ".." + std::to_string(start + count - 1) +
                           "; cannot resume");
    for (io::EstimateRecord& r :
         io::ReadEstimateLog(out / "estimates.bin", set.size(), frame_at(0), c.frame, backward)) {
      motion.poses.push_back(std::move(r.pose));
      errors.push_back(r.error);
    }
    io::TruncateFrameCsv(out / "joints.csv", c.frame, backward);
    io::TruncateFrameCsv(out / "stats.csv", c.frame, backward);
    RestoreEstimator(c, motion.poses, errors, *estimator);
    done = finished;
    summary.resumed_frames = finished;
  } else {
    io::WriteRunSettings(out / "run.json", settings);
    io::FrameStatsWriter(out / "stats.csv", /*append=*/false, /*motion_case=*/learned != nullptr);
    io::JointTrackWriter(out / "joints.csv", io::UmbraJointNames());
    io::EstimateLogWriter(out / "estimates.bin", set.size(), /*append=*/false);
    fs::remove(out / "checkpoint.bin");
    estimator->Initialize(pose);
  }

  // --- The run.
  std::unique_ptr<tbb::global_control> threads;
  if (options.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    options.threads);
  const body::BodyModel model(motion.shape);
  observe::SilhouetteError evaluator(model, set, rig, options.detail_px,
                                     1 + estimator->CoarseLevel());
  io::JointTrackWriter joints(out / "joints.csv", io::UmbraJointNames(), /*append=*/true);
  io::FrameStatsWriter stats(out / "stats.csv", /*append=*/true);
  io::EstimateLogWriter estimates(out / "estimates.bin", set.size(), /*append=*/true);
  body::PoseState state(model);
  // motion.json is rewritten whole, so not after every frame of a long recording: every
  // kMotionFileFrames frames and at the end (joints.csv and estimates.bin grow per frame).
  constexpr int kMotionFileFrames = 25;
  // The motion files run forwards in time, also for a backward pass.
  auto ascending = [&] {
    if (!backward) return motion;
    io::Motion m = motion;
    std::reverse(m.poses.begin(), m.poses.end());
    m.first_frame = start + count - static_cast<int>(m.poses.size());
    return m;
  };
  auto write_motion = [&] { io::WriteMotion(out / "motion.json", ascending()); };
  // Overlays are a view of the work, never a reason to lose it: any failure to draw them turns
  // them off with a warning and tracking goes on.
  std::unique_ptr<exporting::OverlayWriter> overlays;
  auto overlay_failed = [&](const std::string& what) {
    summary.warnings.push_back("overlays turned off: " + what);
    overlays.reset();
  };
  if (options.overlays) {
    try {
      overlays = std::make_unique<exporting::OverlayWriter>(capture, camera_index, motion.shape,
                                                            set, out / "overlays");
    } catch (const std::exception& e) {
      overlay_failed(e.what());
    }
  }
  learn::ChangeDetector change(options.change_threshold, options.change_pixels_per_megapixel);
  if (learned) learned->Start(out);
  estimate::Estimator* previous = estimator.get();
  for (; done < count; ++done) {
    const int frame = frame_at(done);
    const std::vector<image::Mask> masks = foreground.Read(frame);
    evaluator.SetFrame(masks);
    // Alg. 6.1: no motion, known motion or unknown motion (the full step).
    MotionModelRun::Choice choice{.step = estimator.get()};
    if (learned)
      choice = learned->Choose(ForegroundMoved(change, masks), motion.poses, errors, evaluator,
                               estimator.get(), previous);
    estimate::Estimator* step = choice.step;
    if (reseeding && done > 0) {
      // The reference explained the frame just finished better: restart from its estimate there
      // (every lost frame so far was a search failure, so the better-explained pose is the
      // better start), with its velocity.
      const int just = frame_at(done - 1) - start;
      if (pass.reference_errors[just] < pass.restart_ratio * errors.back()) {
        estimator->Initialize(pass.reference_poses[just]);
        std::vector<Eigen::VectorXd> recent;
        if (done > 1) recent.push_back(pass.reference_poses[frame_at(done - 2) - start]);
        recent.push_back(pass.reference_poses[just]);
        estimator->SetHistory(recent);
        std::vector<double> recent_errors(errors.end() - std::min<size_t>(40, errors.size()),
                                          errors.end());
        recent_errors.back() = pass.reference_errors[just];
        estimator->SetErrorHistory(recent_errors);
        ++summary.reseeded;
      }
    }
    estimate::FrameResult r = step->Step(evaluator, frame, options.seed);
    previous = step;
    r.evaluations += choice.extra_evaluations;
    motion.poses.push_back(r.estimate);
    errors.push_back(r.estimate_error);

    state.Update(set.ToAngles(r.estimate));
    const auto points = state.JointPoints();
    Eigen::Matrix3Xd m(3, points.size());
    for (size_t i = 0; i < points.size(); ++i) m.col(i) = points[i];
    joints.Write(frame, frame / capture.fps, m);
    stats.Write({.frame = frame,
                 .evaluations = r.evaluations,
                 .seconds = r.seconds,
                 .survival = r.survival_mean,
                 .best_error = r.best_error,
                 .layers = r.layers,
                 .restarts = r.restarts,
                 .estimate_error = r.estimate_error,
                 .retried = r.retried,
                 .motion_case = learned ? learn::FrameCaseName(choice.frame_case) : ""});
    if (learned) learned->Observe(frame, r.estimate, choice, summary);
    estimates.Write({.frame = frame, .error = r.estimate_error, .pose = r.estimate});
    const estimate::ParticleSet& particles = step->particles();
    io::WriteCheckpoint(out / "checkpoint.bin", {.frame = frame,
                                                 .states = particles.states(),
                                                 .weights = particles.weights(),
                                                 .errors = particles.errors()});
    if ((done + 1) % kMotionFileFrames == 0) write_motion();
    if (overlays) {
      try {
        overlays->WriteFrame(frame, r.estimate, &masks);
      } catch (const std::exception& e) {
        overlay_failed("frame " + std::to_string(frame) + ": " + e.what());
      }
    }

    summary.seconds += r.seconds;
    summary.evaluations += r.evaluations;
    summary.restarts += r.restarts;
    summary.retries += r.retried ? 1 : 0;
    if (progress) progress({frame, done + 1, count, r});
  }
  summary.frames = count;
  write_motion();
  if (learned) {
    learned->Finish(options.motion_model_out.empty() ? out / "motion_graph.umg"
                                                     : fs::path(options.motion_model_out),
                    out, summary);
  }
  const io::Motion forwards = ascending();
  if (backward) {
    // joints.csv was appended from the last frame down; readers expect rising frame numbers.
    io::WriteJointTrack(out / "joints.csv", io::ComputeJointTrack(forwards));  // atomically
  }
  io::WriteBvh(out / "motion.bvh", io::MotionToBvh(forwards));
  io::WriteTrc(out / "motion.trc", io::ComputeJointTrack(forwards), motion.fps);
  if (overlays) {
    try {
      std::vector<int> frames;
      for (int f = start; f < start + count; ++f) frames.push_back(f);
      const exporting::OverlayFiles files = overlays->Finish(frames, capture.fps);
      summary.contact_sheet = files.contact_sheet;
      for (const auto& w : files.warnings) summary.warnings.push_back("overlays: " + w);
    } catch (const std::exception& e) {
      overlay_failed(e.what());
    }
  }
  return summary;
}

nlohmann::json ToJson(const TrackSummary& s) {
  nlohmann::json j = {{"frames", s.frames},     {"resumed_frames", s.resumed_frames},
                      {"seconds", s.seconds},   {"evaluations", s.evaluations},
                      {"restarts", s.restarts}, {"retries", s.retries},
                      {"out", s.out.string()},  {"trc", (s.out / "motion.trc").string()},
                      {"warnings", s.warnings}};
  if (!s.contact_sheet.empty()) j["contact_sheet"] = s.contact_sheet.string();
  if (s.initialized)
    j["init"] = {{"seconds", s.init_seconds},
                 {"stature_mm", s.init_stature_mm},
                 {"mean_iou", s.init_mean_iou},
                 {"file", (s.out / "init.json").string()}};
  if (s.motion_model) {
    j["motion_model"] = {
        {"no_motion_frames", s.no_motion_frames},
        {"known_frames", s.known_frames},
        {"unknown_frames", s.unknown_frames},
        {"reduced_fraction",
         s.frames > 0 ? double(s.no_motion_frames + s.known_frames) / s.frames : 0.0},
        {"graph_vertices", s.graph_vertices},
        {"labels", s.labels}};
  }
  if (!s.subjects.empty()) j["subjects"] = s.subjects;
  if (s.offline)
    j["offline"] = {{"backward_frames", s.backward_frames},
                    {"restarted_from_forward", s.reseeded},
                    {"velocity_violations_merged", s.velocity_violations_merged},
                    {"velocity_violations", s.velocity_violations},
                    {"table", (s.out / "offline.csv").string()}};
  return j;
}

}  // namespace umbra::track
