#include "umbra/track/scene_tracker.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "umbra/body/kinematics.h"
#include "umbra/environment/layers.h"
#include "umbra/export/overlay.h"
#include "umbra/image/image_file.h"
#include "umbra/image/morphology.h"
#include "umbra/io/joint_track.h"
#include "umbra/io/motion_file.h"
#include "umbra/io/retarget.h"
#include "umbra/io/run_files.h"
#include "umbra/io/trc.h"
#include "umbra/math/random.h"
#include "umbra/observe/appearance.h"
#include "umbra/observe/colour_shape_error.h"
#include "umbra/observe/foreground.h"
#include "umbra/observe/silhouette_error.h"
#include "umbra/render/triangle_index.h"
#include "umbra/track/motion_model_run.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::track {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// Colours are refined from the estimates every this many frames (5.1.2: "refined, as tracking
// progresses"); learning from every frame would let a bad estimate teach its errors quickly.
constexpr int kRefineEveryFrames = 10;
// Pixels of the other people's models grown by this much before they block (estimates are off
// by a few pixels at their outlines).
constexpr int kOcclusionGrowPx = 3;
// Non-human regions smaller than this stay foreground (colour noise on the person).
constexpr std::int64_t kMinRemovedArea = 40;

struct Person {
  std::string name;
  fs::path out;
  std::unique_ptr<body::BodyModel> model;
  std::unique_ptr<estimate::Estimator> estimator;
  std::unique_ptr<observe::SilhouetteError> shape;
  observe::TriangleColours colours;
  std::unique_ptr<observe::ColourShapeError> colour;
  std::vector<std::uint8_t> human;  // HumanLookup of its colours
  io::Motion motion;
  Eigen::VectorXd initial_pose;  // capture.toml's, in the run's set
  Eigen::VectorXd pose;          // the latest estimate (or the initial pose)
  std::uint64_t seed = 0;
  std::unique_ptr<io::JointTrackWriter> joints;
  std::unique_ptr<io::FrameStatsWriter> stats;
  std::unique_ptr<io::EstimateLogWriter> estimates;
  // With --motion-model: the person's own graph and reduced steps (a graph holds one person's
  // motion and where it is in it), the step of the last frame and the errors so far.
  std::unique_ptr<MotionModelRun> learned;
  estimate::Estimator* previous = nullptr;
  std::vector<double> errors;
};

// run.json of one subject's folder: the one-person settings, and what the scene adds.
Json SceneRunSettings(const io::Capture& capture, const TrackOptions& o, int start, int count,
                      const std::vector<std::string>& cameras, const std::string& subject) {
  Json j = RunSettings(capture, o, start, count, cameras);
  j["appearance"] = o.appearance;
  j["layers"] = o.layers;
  j["subject"] = subject;
  return j;
}

// Depth of a person's pelvis in a camera (for the depth order of 5.3.4).
double Depth(const camera::Camera& cam, const body::BodyModel& model, const body::ParameterSet& set,
             const Eigen::VectorXd& pose) {
  body::PoseState state(model);
  state.Update(set.ToAngles(pose));
  return cam.ToCamera(state.JointCentre(body::kBEC)).z();
}

}  // namespace

bool UsesSceneTracker(const io::Capture& capture, const TrackOptions& options) {
  return options.appearance || options.layers || options.subjects.size() > 1 ||
         (options.subjects.empty() && capture.subjects.size() > 1);
}

const std::vector<cv::Scalar>& PersonColours() {
  static const std::vector<cv::Scalar> colours = {{0, 230, 0},   {0, 160, 255}, {255, 80, 255},
                                                  {255, 255, 0}, {0, 0, 255},   {255, 0, 0}};
  return colours;
}

TrackSummary TrackScene(const io::Capture& capture, const fs::path& out,
                        const TrackOptions& options,
                        const std::function<void(const FrameReport&)>& progress) {
  // --- Everything that can be refused is checked before any work starts.
  io::ValidateOptions validate;
  validate.cameras = options.cameras;
  io::ValidateCapture(capture, validate);
  const std::string toml = capture.Resolve("capture.toml").string();
  if (!options.motion_model.empty() && options.resume)
    throw InputError("--resume", "", "a run with --motion-model cannot be resumed");
  const body::ParameterSet& set = body::ParameterSet::Get(options.set);
  std::vector<int> subject_index;
  if (options.subjects.empty()) {
    for (int i = 0; i < static_cast<int>(capture.subjects.size()); ++i) subject_index.push_back(i);
  } else {
    std::set<std::string> seen;
    for (const std::string& name : options.subjects) {
      if (!seen.insert(name).second) throw InputError("--subjects", name, "subject named twice");
      int found = -1;
      for (int i = 0; i < static_cast<int>(capture.subjects.size()); ++i)
        if (capture.subjects[i].name == name) found = i;
      if (found < 0) throw InputError("--subjects", name, "no such subject in " + toml);
      subject_index.push_back(found);
    }
  }
  if (subject_index.empty()) throw InputError(toml, "key subjects", "no subject to track");
  if (!options.motion_model_out.empty() && subject_index.size() > 1)
    throw InputError("--save-graph", options.motion_model_out,
                     "several people are tracked, each with a graph of their own: it is saved "
                     "as motion_graph.umg in their folder");
  {
    std::set<std::string> names;
    for (int i : subject_index) {
      const io::CaptureSubject& s = capture.subjects[i];
      const std::string key = "key subjects[" + std::to_string(i) + "]";
      if (!s.shape) throw InputError(toml, key, "subject " + s.name + " has no shape to track");
      if (!names.insert(s.name).second)
        throw InputError(toml, key, "two subjects are named " + s.name);
      const body::ParameterSet& is =
          body::ParameterSet::Get(s.initial_set, "subjects.initial_pose.set");
      if (s.initial_values.size() != is.size())
        throw InputError(toml, key + ".initial_pose",
                         "expected " + std::to_string(is.size()) + " values");
    }
  }
  const bool colour_images = capture.realism != "clean";
  if ((options.appearance || options.layers) && !colour_images)
    throw InputError("--appearance/--layers", capture.realism,
                     "the colour appearance model needs colour images; " + toml +
                         " has binary silhouettes (realism clean)");

  std::vector<std::string> names = options.cameras;
  if (names.empty())
    for (const auto& c : capture.cameras) names.push_back(c.name);
  std::vector<int> camera_index;
  for (const auto& n : names) camera_index.push_back(capture.FindCamera(n));
  const camera::Rig rig = capture.rig.Subset(names, "--cameras");
  const int cams = static_cast<int>(rig.size());
  // The blocking layers I_B (5.2.2), once: user polygons or the scene's occluder boxes.
  std::vector<image::Mask> blocking(cams);
  if (options.layers)
    for (int c = 0; c < cams; ++c)
      blocking[c] = environment::BlockingLayer(capture, camera_index[c]);
  observe::ForegroundSource foreground(capture, camera_index, options.segmentation);
  std::unique_ptr<io::FrameSource> images =
      colour_images ? io::OpenFrameSource(capture, io::CaptureStream::kImages) : nullptr;

  const auto [start, count] = ResolveFrameRange(capture, options);
  estimate::EstimatorOptions estimator_options;
  estimator_options.budget = options.budget;
  estimator_options.thesis_only = options.thesis_only;
  estimator_options.retries = options.retries.value_or(true);
  if (options.coarse_layers >= 0) estimator_options.coarse_layers = options.coarse_layers;

  const bool several = subject_index.size() > 1;
  // The colour models are learned at the first frame and refined every kRefineEveryFrames.
  const bool use_colour = images && (options.appearance || options.layers || several);
  auto refines_colours = [&](int frame) {
    return use_colour && (frame == start || (frame - start) % kRefineEveryFrames == 0);
  };
  const observe::ColourLut lut;
  std::vector<std::unique_ptr<Person>> people;
  for (size_t k = 0; k < subject_index.size(); ++k) {
    const io::CaptureSubject& s = capture.subjects[subject_index[k]];
    auto p = std::make_unique<Person>();
    p->name = s.name;
    p->out = several ? out / s.name : out;
    p->model = std::make_unique<body::BodyModel>(*s.shape);
    p->estimator = estimate::MakeEstimator(options.strategy, set, capture.fps, estimator_options);
    p->previous = p->estimator.get();
    if (!options.motion_model.empty())
      p->learned = std::make_unique<MotionModelRun>(options, set, capture.fps, estimator_options,
                                                    p->out.filename().string());
    p->shape = std::make_unique<observe::SilhouetteError>(*p->model, set, rig, options.detail_px,
                                                          1 + p->estimator->CoarseLevel());
    if (options.appearance)
      p->colour = std::make_unique<observe::ColourShapeError>(
          *p->shape, *p->model, set, rig, p->colours, lut, observe::ColourShapeError::Options{});
    const body::ParameterSet& is = body::ParameterSet::Get(s.initial_set);
    p->initial_pose = is.ConvertTo(io::PoseFromFileUnits(is, s.initial_values), set);
    set.Clamp(p->initial_pose);
    p->pose = p->initial_pose;
    p->motion.set = &set;
    p->motion.fps = capture.fps;
    p->motion.first_frame = start;
    p->motion.shape = *s.shape;
    p->seed = k == 0 ? options.seed : math::MixSeeds(options.seed, 0x9E0F1E, k);
    people.push_back(std::move(p));
  }
  std::vector<std::string> subjects;
  for (const auto& p : people) subjects.push_back(p->name);
  auto settings_of = [&](const Person& p) {
    return SceneRunSettings(capture, options, start, count, names, p.name);
  };

  // One checkpoint for the whole run, written after the last person of every frame: the frame's
  // commit point (docs/run-files.md). Each person's rows and records of a frame are appended
  // before it, so a kill between two people leaves rows that a resume drops.
  const fs::path checkpoint_file = out / "checkpoint.bin";
  TrackSummary summary;
  int done = 0;  // frames finished (start + done is the next)
  if (options.resume && fs::exists(checkpoint_file)) {
    const io::SceneCheckpoint c = io::ReadSceneCheckpoint(checkpoint_file);
    auto listed = [](const std::vector<std::string>& v) {
      std::string s;
      for (const std::string& name : v) s += (s.empty() ? "" : ", ") + name;
      return s;
    };
    if (c.subjects != subjects)
      throw InputError(checkpoint_file.string(), "",
                       "holds the subjects " + listed(c.subjects) + ", this run tracks " +
                           listed(subjects) + " (--subjects); cannot resume");
    for (const auto& p : people) {
      const fs::path run = p->out / "run.json";
      if (!fs::exists(run))
        throw InputError(
            run.string(), "",
            "missing: the earlier run's folder of subject " + p->name + " is gone; cannot resume");
      io::CheckSameRunSettings(run, io::ReadRunSettings(run), settings_of(*p));
    }
    const int finished = c.frame - start + 1;
    if (finished <= 0 || finished > count)
      throw InputError(checkpoint_file.string(), "",
                       "holds frame " + std::to_string(c.frame) + ", outside the run's frames " +
                           std::to_string(start) + ".." + std::to_string(start + count - 1) +
                           "; cannot resume");
    for (size_t k = 0; k < people.size(); ++k)
      if (c.people[k].states.rows() != set.size())
        throw InputError(checkpoint_file.string(), "subject " + people[k]->name,
                         "dimension does not match the set");
    for (size_t k = 0; k < people.size(); ++k) {
      Person& p = *people[k];
      std::vector<double> errors;
      for (io::EstimateRecord& r :
           io::ReadEstimateLog(p.out / "estimates.bin", set.size(), start, c.frame)) {
        p.motion.poses.push_back(std::move(r.pose));
        errors.push_back(r.error);
      }
      io::TruncateFrameCsv(p.out / "joints.csv", c.frame);
      io::TruncateFrameCsv(p.out / "stats.csv", c.frame);
      RestoreEstimator(c.people[k], p.motion.poses, errors, *p.estimator);
      p.pose = p.motion.poses.back();
    }
    done = finished;
    summary.resumed_frames = finished;
  } else {
    fs::remove(checkpoint_file);  // first: an old checkpoint never meets the new files
    for (const auto& p : people) {
      fs::create_directories(p->out);
      io::WriteRunSettings(p->out / "run.json", settings_of(*p));
      io::FrameStatsWriter(p->out / "stats.csv", /*append=*/false,
                           /*motion_case=*/p->learned != nullptr);
      io::JointTrackWriter(p->out / "joints.csv", io::UmbraJointNames());
      io::EstimateLogWriter(p->out / "estimates.bin", set.size(), /*append=*/false);
      p->estimator->Initialize(p->pose);
    }
  }
  for (const auto& p : people) {
    p->stats = std::make_unique<io::FrameStatsWriter>(p->out / "stats.csv", /*append=*/true);
    p->joints = std::make_unique<io::JointTrackWriter>(p->out / "joints.csv", io::UmbraJointNames(),
                                                       /*append=*/true);
    p->estimates = std::make_unique<io::EstimateLogWriter>(p->out / "estimates.bin", set.size(),
                                                           /*append=*/true);
    if (p->learned) p->learned->Start(p->out);
  }

  std::unique_ptr<tbb::global_control> threads;
  if (options.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    options.threads);

  // Overlays: every person in its own colour on one picture per camera and frame.
  std::vector<std::unique_ptr<exporting::OverlayPainter>> painters;
  summary.out = out;
  summary.subjects = subjects;
  if (options.overlays) {
    for (size_t k = 0; k < people.size(); ++k) {
      exporting::OverlayStyle style;
      style.model_outline = PersonColours()[k % PersonColours().size()];
      style.legend = k == 0;
      painters.push_back(
          std::make_unique<exporting::OverlayPainter>(*people[k]->model, set, rig, style));
    }
    for (const std::string& n : names) fs::create_directories(out / "overlays" / n);
  }

  // The model silhouette of person j in camera c at its latest pose.
  auto silhouette = [&](const Person& p, int c) {
    return image::Mask::FromSpans(p.shape->Render(p.pose, c));
  };
  // Learns every person's colours from the frame's images at their current poses: pixels that
  // are foreground, not blocked, and where no other person's model is nearer (5.1.2).
  auto learn = [&](const std::vector<image::Mask>& masks, const std::vector<cv::Mat>& voxels) {
    for (size_t k = 0; k < people.size(); ++k) {
      Person& p = *people[k];
      body::PoseState state(*p.model);
      state.Update(set.ToAngles(p.pose));
      for (int c = 0; c < cams; ++c) {
        image::Mask usable = masks[c];
        if (options.layers) usable = image::And(usable, blocking[c]);
        const double own_depth = Depth(rig[c], *p.model, set, p.pose);
        for (size_t j = 0; j < people.size(); ++j) {
          if (j == k) continue;
          const double other_depth = Depth(rig[c], *people[j]->model, set, people[j]->pose);
          if (other_depth < own_depth)
            usable =
                image::Diff(usable, image::Dilate(silhouette(*people[j], c), kOcclusionGrowPx));
        }
        render::TriangleIndexImage index(rig[c].width(), rig[c].height());
        render::TriangleIndexScratch scratch;
        render::RenderTriangleIndex(rig[c], state.WorldVertices(), p.model->surface(),
                                    body::PartMask().set(), index, scratch);
        p.colours.Learn(rig[c], state.WorldVertices(), p.model->surface(), index, voxels[c],
                        &usable);
      }
      p.human = p.colours.HumanLookup(lut);
    }
  };

  // A frame's foreground masks, and with colour images the images (BGR) and their VoxelImages.
  struct FrameImages {
    std::vector<image::Mask> masks;
    std::vector<cv::Mat> bgr, voxels;
  };
  auto read_frame = [&](int frame) {
    FrameImages f{foreground.Read(frame), std::vector<cv::Mat>(cams), std::vector<cv::Mat>(cams)};
    if (images)
      for (int c = 0; c < cams; ++c) {
        f.bgr[c] = images->Read(frame, camera_index[c]);
        if (f.bgr[c].channels() == 1) cv::cvtColor(f.bgr[c], f.bgr[c], cv::COLOR_GRAY2BGR);
        f.voxels[c] = observe::VoxelImage(f.bgr[c]);
      }
    return f;
  };

  if (done > 0) {
    // The colour models are cumulative and not in the checkpoint: learn them again from the
    // refine frames already tracked, each at the poses it was learned at (every person's
    // estimate of the frame before, the initial poses at the first frame), as the uninterrupted
    // run did. Learning is a deterministic function of those poses, masks and images.
    for (int frame = start; frame < start + done; ++frame) {
      if (!refines_colours(frame)) continue;
      for (const auto& p : people)
        p->pose = frame == start ? p->initial_pose : p->motion.poses[frame - 1 - start];
      const FrameImages f = read_frame(frame);
      learn(f.masks, f.voxels);
    }
    for (const auto& p : people) p->pose = p->motion.poses.back();
  }

  const bool motion_models = !options.motion_model.empty();
  learn::ChangeDetector change(options.change_threshold, options.change_pixels_per_megapixel);
  for (int frame = start + done; frame < start + count; ++frame) {
    const FrameImages images_of_frame = read_frame(frame);
    const std::vector<image::Mask>& masks = images_of_frame.masks;
    const std::vector<cv::Mat>& bgr = images_of_frame.bgr;
    const std::vector<cv::Mat>& voxels = images_of_frame.voxels;
    if (refines_colours(frame)) learn(masks, voxels);
    // Alg. 6.1's no-motion test, once per frame for everyone: on the whole scene's foreground.
    const bool moved = motion_models && ForegroundMoved(change, masks);

    // I_H of anyone (5.2.1 with several people: the others are human-looking foreground that
    // the occlusion step below handles) and the layers of Eq. 5.5-5.9, once per camera.
    std::vector<environment::Layers> layers(cams);
    std::vector<std::uint8_t> anyone;
    if (options.layers) {
      anyone.assign(observe::kColourVoxels, 0);
      for (const auto& p : people)
        for (int v = 0; v < observe::kColourVoxels; ++v) anyone[v] |= p->human[v];
    }
    for (int c = 0; c < cams; ++c) {
      if (options.layers) {
        layers[c] = environment::ApplyLayers(
            masks[c], blocking[c], environment::HumanMask(voxels[c], anyone),
            {.min_removed_area = kMinRemovedArea, .grow_removed_px = 1});
      } else {
        layers[c].foreground = masks[c];
        layers[c].processed = image::Mask::Full(masks[c].width(), masks[c].height());
        layers[c].removed = image::Mask(masks[c].width(), masks[c].height());
      }
    }

    // With overlays, the layers as pictures too (grey blocked, white foreground kept, red
    // foreground removed as not human): out/layers/<camera>/<frame>.png.
    if (!painters.empty() && options.layers) {
      try {
        for (int c = 0; c < cams; ++c) {
          const fs::path dir = out / "layers" / names[c];
          fs::create_directories(dir);
          image::WriteImageAtomically(dir / (io::FormatFramePath("%06d", frame) + ".png"),
                                      environment::LayersPicture(layers[c]));
        }
      } catch (const std::exception& e) {
        summary.warnings.push_back(std::string("overlays turned off: ") + e.what());
        painters.clear();
      }
    }
    estimate::FrameResult last;
    for (size_t k = 0; k < people.size(); ++k) {
      Person& p = *people[k];
      std::vector<image::Mask> fg(cams), blocked(cams);
      for (int c = 0; c < cams; ++c) {
        fg[c] = layers[c].foreground;
        image::Mask b =
            options.layers ? layers[c].Blocked() : image::Mask(masks[c].width(), masks[c].height());
        if (several) {
          const double own_depth = Depth(rig[c], *p.model, set, p.pose);
          for (size_t j = 0; j < people.size(); ++j) {
            if (j == k) continue;
            const Person& q = *people[j];
            const bool in_front = Depth(rig[c], *q.model, set, q.pose) < own_depth;
            image::Mask looks_like_self;
            if (use_colour && !in_front) {
              std::vector<std::uint8_t> own_only(observe::kColourVoxels);
              for (int v = 0; v < observe::kColourVoxels; ++v)
                own_only[v] = p.human[v] && !q.human[v];
              looks_like_self = environment::HumanMask(voxels[c], own_only);
            }
            b = image::Or(b, environment::PersonOcclusion(silhouette(q, c), in_front,
                                                          looks_like_self, kOcclusionGrowPx));
          }
        }
        blocked[c] = std::move(b);
      }
      p.shape->SetFrame(fg, blocked);
      const Evaluator* evaluator = p.shape.get();
      if (p.colour) {
        p.colour->SetFrame(voxels, blocked);
        evaluator = p.colour.get();
      }
      // Alg. 6.1 with a motion model: no motion, known motion or unknown motion (the full step).
      MotionModelRun::Choice choice{.step = p.estimator.get()};
      if (p.learned)
        choice = p.learned->Choose(moved, p.motion.poses, p.errors, *evaluator, p.estimator.get(),
                                   p.previous);
      estimate::FrameResult r = choice.step->Step(*evaluator, frame, p.seed);
      p.previous = choice.step;
      r.evaluations += choice.extra_evaluations;
      p.errors.push_back(r.estimate_error);
      p.pose = r.estimate;
      p.motion.poses.push_back(r.estimate);
      body::PoseState state(*p.model);
      state.Update(set.ToAngles(r.estimate));
      const auto points = state.JointPoints();
      Eigen::Matrix3Xd m(3, points.size());
      for (size_t i = 0; i < points.size(); ++i) m.col(i) = points[i];
      p.joints->Write(frame, frame / capture.fps, m);
      p.stats->Write({.frame = frame,
                      .evaluations = r.evaluations,
                      .seconds = r.seconds,
                      .survival = r.survival_mean,
                      .best_error = r.best_error,
                      .layers = r.layers,
                      .restarts = r.restarts,
                      .estimate_error = r.estimate_error,
                      .retried = r.retried,
                      .motion_case = p.learned ? learn::FrameCaseName(choice.frame_case) : ""});
      if (p.learned) p.learned->Observe(frame, r.estimate, choice, summary);
      p.estimates->Write({.frame = frame, .error = r.estimate_error, .pose = r.estimate});
      summary.seconds += r.seconds;
      summary.evaluations += r.evaluations;
      summary.restarts += r.restarts;
      summary.retries += r.retried ? 1 : 0;
      last = r;
    }
    // The commit point: every person's particle set after this frame, in one file.
    io::SceneCheckpoint checkpoint;
    checkpoint.frame = frame;
    checkpoint.subjects = subjects;
    for (const auto& p : people) {
      const estimate::ParticleSet& particles = p->previous->particles();
      checkpoint.people.push_back({.frame = frame,
                                   .states = particles.states(),
                                   .weights = particles.weights(),
                                   .errors = particles.errors()});
    }
    io::WriteSceneCheckpoint(checkpoint_file, checkpoint);
    if (!painters.empty()) {
      try {
        for (int c = 0; c < cams; ++c) {
          cv::Mat picture = images ? bgr[c].clone() : masks[c].ToMat();
          for (size_t k = 0; k < people.size(); ++k)
            picture = painters[k]->Draw(picture, c, people[k]->pose, nullptr,
                                        k == 0 ? names[c] + " frame " + std::to_string(frame) : "");
          const fs::path path =
              out / "overlays" / names[c] / (io::FormatFramePath("%06d", frame) + ".png");
          image::WriteImageAtomically(path, picture);
        }
      } catch (const std::exception& e) {
        summary.warnings.push_back(std::string("overlays turned off: ") + e.what());
        painters.clear();
      }
    }
    if (progress) progress({frame, frame - start + 1, count, last});
  }
  summary.frames = count;
  for (const auto& p : people) {
    if (p->learned)
      p->learned->Finish(options.motion_model_out.empty() ? p->out / "motion_graph.umg"
                                                          : fs::path(options.motion_model_out),
                         p->out, summary);
    io::WriteMotion(p->out / "motion.json", p->motion);  // atomically, as every writer
    io::WriteBvh(p->out / "motion.bvh", io::MotionToBvh(p->motion));
    io::WriteTrc(p->out / "motion.trc", io::ComputeJointTrack(p->motion), p->motion.fps);
  }
  return summary;
}

}  // namespace umbra::track
