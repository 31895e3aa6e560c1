// The tracking run: reads a capture frame by frame, estimates each frame's pose with a particle
// filter against the silhouettes (thesis chapter 4), and writes the results as it goes, so a
// long run never loses finished work and can be resumed.
//
// Output folder (docs/run-files.md; io/run_files.h reads and writes the run files):
//   joints.csv     the 37 joint points per frame (joint_track.h), appended per frame
//   stats.csv      one row of diagnostics per frame (io::FrameStats), appended per frame
//   estimates.bin  every frame's estimate and error, bit for bit, appended per frame
//   checkpoint.bin the particle set after the last finished frame (for --resume)
//   motion.json    the estimated motion (motion_file.h), every 25 frames and at the end
//   motion.bvh     the motion as BVH (written when the run ends)
//   motion.trc     the joint points as OpenSim markers (io/trc.h; when the run ends)
//   overlays/      with TrackOptions::overlays: the estimate drawn over the tracking cameras'
//                  images per frame as it is estimated, the videos and the contact sheet at the
//                  end (export/overlay.h)
//   run.json       the settings of the run (a resume must use the same)
//   init.json      when the capture had no initial pose or shape: the shape and first pose the
//                  automatic initialisation found (a one-frame motion file)
// and with a self-trained motion model (--motion-model):
//   motion_graph.umg  the grown motion graph (written when the run ends)
//   labels.csv        the activity labels per frame, HMM-smoothed (when the graph has labels)
//   labels_raw.csv    the nearest-neighbour labels, appended per frame
// Nothing is rewritten whole per frame, so the cost of a frame does not grow with the
// recording's length; frames are read one at a time.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "umbra/body/body_model.h"
#include "umbra/estimate/estimator.h"
#include "umbra/image/segmenter.h"
#include "umbra/io/capture.h"
#include "umbra/io/run_files.h"
#include "umbra/observe/silhouette_error.h"

namespace umbra::track {

struct TrackOptions {
  std::string strategy = "bihs";     // built-in name or strategy file (estimate::MakeEstimator)
  std::string set = "tracking";      // parameter set
  std::vector<std::string> cameras;  // subset of the capture's cameras; empty = all
  int start = -1;                    // first frame number; < 0: the capture's first
  int frames = -1;                   // number of frames; < 0: to the end of the capture
  int threads = 0;                   // worker threads; 0 = all cores
  std::uint64_t seed = 1;
  int budget = 0;  // > 0: evaluations per frame (EstimatorOptions::budget)
  // true: the bare thesis strategy, none of the additions (EstimatorOptions::thesis_only)
  bool thesis_only = false;
  // The strategy's retries ([retry]): unset = on for the one-pass tracking, off in the offline
  // mode's passes (its backward pass does their job, for about the same time).
  std::optional<bool> retries;
  // Level of detail of the model silhouettes, pixels (observe::SilhouetteError; 0 = full).
  float detail_px = observe::SilhouetteError::kDefaultDetailTolerancePx;
  bool resume = false;
  // Draw the estimate over the tracking cameras' images into out/overlays/ as the run goes.
  // Not a setting of the run (it does not change the result): a resume may switch it.
  bool overlays = false;
  // Background subtraction of colour captures (image::MakeSegmenter: codebook, median, mog2,
  // knn); recorded in run.json, a resume must use the same.
  std::string segmentation = image::kDefaultSegmentation;
  // A capture whose subject has no initial pose or no shape is initialised first, from the
  // silhouettes alone (initialize/initializer.h, umbra init), with this run's cameras, start
  // frame, seed and threads; the result goes to init.json in the output folder (the capture is
  // not changed). false: such a capture is refused.
  bool initialize = true;
  // Self-trained motion model (thesis 6.1.2, Alg. 6.1; docs/motion-graph.md): the motion graph
  // file to start from (a missing file starts an empty graph). Empty: the general motion model
  // of 4.2 alone. Each frame then takes one of three cases: no motion (the minimal-variance
  // step: a sixth of the particles and of the variance), known motion (the predicted poses,
  // weighted, then the low-variance step: a quarter of both) or unknown motion (the full step,
  // and the estimate joins the graph after `update_delay_s`).
  std::string motion_model;
  // Where the grown graph is written at the end (empty: <out>/motion_graph.umg).
  std::string motion_model_out;
  bool learn = true;                           // false: the graph only predicts, it does not grow
  double new_graph_eps_sn_mm = 50.0;           // eps_sn of an empty graph started here (Eq. 6.6)
  double update_delay_s = 2.0;                 // delay before new vertices are searched (6.1.2)
  int change_threshold = 50;                   // eps_ad: grey-level difference of a changed pixel
  double change_pixels_per_megapixel = 271.0;  // eps_pc (30 at 384 x 288)
  // Thesis chapter 5 (track/scene_tracker.h): the colour appearance term for the head (5.1),
  // the layered environment model (5.2: blocking layers and non-human foreground filtered by
  // the learned appearance), and which subjects of the capture to track (empty = all; every
  // other tracked person's model is an occluder of each one, 5.3.4).
  bool appearance = false;
  bool layers = false;
  std::vector<std::string> subjects;
  // Coarse to fine (estimate::EstimatorOptions::coarse_layers): the first N layers of every
  // annealing step at a coarse level of detail; < 0: the strategy's (coarse_layers, default 0).
  // Recorded in run.json only when set, so runs from before it still resume.
  int coarse_layers = -1;
  // Offline mode (track/offline.h, docs/tracking.md): a forward pass, then a backward pass from
  // the last frame that restarts from the forward estimate wherever that explained the frame
  // before better; per frame the estimate with the lower silhouette error, smoothed.
  bool offline = false;
  // The backward pass restarts from the forward estimate of the frame it has just finished when
  // the forward error there is below this fraction of its own (1: whenever it is lower; smaller
  // values keep the backward pass more independent of the forward one).
  double offline_restart_ratio = 1.0;
};

// How one pass of the single-person tracking runs. The default is the plain forward pass; the
// offline mode's backward pass sets the rest.
struct PassOptions {
  bool backward = false;  // frames from the last of the run down to the first
  // Start from this pose (of the run's parameter set) and shape instead of the capture's
  // initial pose or the automatic initialisation.
  std::optional<Eigen::VectorXd> initial_pose;
  std::optional<body::Shape> shape;
  // Another pass's estimates and errors of the run's frames (index: frame - start). Before each
  // frame, when the reference explained the frame this pass has just finished better than this
  // pass did (a lower silhouette error), the pass restarts from the reference's estimate there.
  std::vector<Eigen::VectorXd> reference_poses;
  std::vector<double> reference_errors;
  double restart_ratio = 1.0;  // restart when reference error < restart_ratio * own error
};

struct FrameReport {
  int frame;
  int done;   // frames finished in this run, including resumed ones
  int total;  // frames of the run
  estimate::FrameResult result;
};

struct TrackSummary {
  int frames = 0;
  int resumed_frames = 0;  // frames taken from an earlier run
  double seconds = 0;
  std::int64_t evaluations = 0;
  int restarts = 0;  // limbs whose global search replaced the estimate's (stats.csv restarts)
  int retries = 0;   // frames sampled a second time ([retry]; stats.csv retried)
  // The automatic initialisation, when the capture needed one (TrackOptions::initialize).
  bool initialized = false;
  double init_seconds = 0;     // 0 when a resume took it from init.json
  double init_stature_mm = 0;  // of the shape found
  double init_mean_iou = 0;    // of the first pose found (0 on a resume)
  std::filesystem::path out;
  std::filesystem::path contact_sheet;  // overlays/contact_sheet.png; empty without overlays
  std::vector<std::string> subjects;    // the subjects tracked (out/<subject>/ when several)
  // What went wrong on the side (an overlay that could not be drawn: tracking goes on without
  // overlays rather than losing work).
  std::vector<std::string> warnings;
  // With a motion model: frames per case (stats.csv motion_case) and the graph at the end.
  bool motion_model = false;
  int no_motion_frames = 0, known_frames = 0, unknown_frames = 0;
  int graph_vertices = 0;
  bool labels = false;  // labels.csv written
  // Passes that had a reference (PassOptions): frames restarted from it.
  int reseeded = 0;
  // The offline mode: frames whose estimate came from the backward pass, and frames whose
  // inter-frame change exceeded the velocity limits (Table 3.4) before and after smoothing.
  bool offline = false;
  int backward_frames = 0;
  int velocity_violations_merged = 0;
  int velocity_violations = 0;
};

// The frames of a run: the first (--start; the capture's first when < 0) and how many
// (--frames; to the end of the capture when < 0). Throws InputError("--start" / "--frames")
// when they lie outside the capture.
struct FrameRange {
  int start = 0;
  int count = 0;
};
FrameRange ResolveFrameRange(const io::Capture& capture, const TrackOptions& options);

// A resumed run's estimator, as it was after the checkpoint's frame: the checkpoint's particles,
// the estimates written up to it (the velocity prediction's history) and their errors ([retry]'s
// history). Shared by the one-person and the scene tracker.
void RestoreEstimator(const io::Checkpoint& checkpoint,
                      const std::vector<Eigen::VectorXd>& estimates,
                      const std::vector<double>& errors, estimate::Estimator& estimator);

// Runs the tracking. Refuses, before any work starts, a capture that does not fit
// (ValidateCapture), a colour capture without background clips to segment it by
// (observe::ForegroundSource), and a resume whose run.json differs from `options`. `progress` is
// called after every frame.
TrackSummary Track(const io::Capture& capture, const std::filesystem::path& out,
                   const TrackOptions& options,
                   const std::function<void(const FrameReport&)>& progress = {});

// One pass of the single-person tracking (what Track runs without the scene tracker or the
// offline mode), writing the run files into `out`.
TrackSummary TrackPass(const io::Capture& capture, const std::filesystem::path& out,
                       const TrackOptions& options, const PassOptions& pass,
                       const std::function<void(const FrameReport&)>& progress = {});

// The summary as the JSON document `umbra track --json` prints: frames, resumed_frames, seconds,
// evaluations, restarts, retries, out, trc, warnings, and contact_sheet with overlays.
nlohmann::json ToJson(const TrackSummary& summary);

// The settings of a run as run.json records them; a resume must match them. They include the
// capture's content digest (io::CaptureDigest of the run's frames, key capture_digest), so a
// capture replaced at the same path is not resumed.
nlohmann::json RunSettings(const io::Capture& capture, const TrackOptions& options, int start,
                           int count, const std::vector<std::string>& cameras);

}  // namespace umbra::track
