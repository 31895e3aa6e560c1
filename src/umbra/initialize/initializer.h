// Automatic initialisation: the subject's shape and the pose of the first frame from the
// silhouettes alone, with no user input. Not in the thesis, whose trackers start from a shape and
// a pose given by hand; its open problem (7.2) sketches this: detect a key pose, start an
// optimisation from it, and estimate shape and pose in alternating steps in the learned shape
// space of 3.2.
//
//  1. Where: a visual hull on a floor grid (visual_hull.h) gives the footprint, the top of the
//     person and the principal axes of the upper body.
//  2. Which pose: every key pose of the library (key_poses.h) at 12 headings round the clock,
//     plus the footprint's axes and the direction the person moves in over the first half
//     second, is placed on the footprint and its root searched locally (CompassSearch); each
//     key pose is drawn in the most probable shape of the stature its height implies.
//  3. Refinement: the best few distinct candidates are sampled by BIHS with wide spreads on the
//     first frame, then by the default BIHS with the polish and the limb restarts
//     (estimate/estimator.h); the lowest silhouette error wins.
//  4. Shape: sex and the first PCA coefficients of the shape space (body/shape_space.h),
//     fitted to the silhouettes of several frames by a compass search with a Gaussian prior
//     on the coefficients, alternating with the poses (each frame's pose polished with the new
//     shape), for both sexes; the lower error wins. A last BIHS pass refines the first pose with
//     the fitted shape.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "umbra/body/body_model.h"
#include "umbra/image/segmenter.h"
#include "umbra/initialize/visual_hull.h"
#include "umbra/io/capture.h"

namespace umbra::initialize {

// Statures outside this range (mm) are reported as a likely calibration scale error: no adult
// is that tall or small, but a calibration in the wrong unit or with a wrong board square size
// scales every length the hull and the fit measure.
inline constexpr double kMinPlausibleStatureMm = 1400.0;
inline constexpr double kMaxPlausibleStatureMm = 2100.0;
// The shape coefficients are fitted within this many standard deviations; a fit that ends on
// the bound explains the silhouettes with a body beyond the shape space's people (ANSUR II),
// what a calibration whose scale is off gives even when the stature stays plausible.
inline constexpr double kShapeBoundSd = 3.0;

struct InitOptions {
  std::vector<std::string> cameras;  // subset of the capture's cameras; empty = all
  std::string cameras_source = "--cameras";
  int frame = -1;  // frame to initialise; < 0: the capture's first
  // The shape is fitted over this many frames (the first and later ones spaced frame_spacing_s
  // apart, closer when the capture is short); >= 1, at most the frames the capture has.
  int shape_frames = 3;
  double frame_spacing_s = 0.2;
  std::string sex = "auto";             // "auto" (both fitted, the better wins), "male", "female"
  std::optional<body::Shape> shape;     // given: keep this shape, fit only the pose
  std::optional<Eigen::VectorXd> pose;  // given (tracking set): keep it, skip the pose search
  int shape_components = 6;             // PCA coefficients fitted
  std::uint64_t seed = 1;
  int threads = 0;  // 0 = all cores
  float detail_px = 1.0f;
  // Background subtraction of a colour capture (image::MakeSegmenter; the tracking run's).
  std::string segmentation = image::kDefaultSegmentation;
  // Called when a stage starts ("segmenting", "footprint", "candidates", "refining", "shape",
  // "final").
  std::function<void(const std::string& stage)> progress;
};

struct CameraFit {
  std::string camera;
  std::int64_t foreground_px = 0;  // COUNT(F)
  std::int64_t model_px = 0;       // COUNT(P)
  std::int64_t error_px = 0;       // COUNT(XOR(P, F)), Eq. 4.26
  double iou = 0;                  // COUNT(AND) / COUNT(OR)
};

struct InitResult {
  int frame = 0;
  Eigen::VectorXd pose;  // tracking set, internal units
  body::Shape shape;
  std::string sex;                 // "male" / "female"; "given" for a given shape
  Eigen::VectorXd coefficients;    // the fitted PCA coefficients of that sex (empty when given)
  double stature_mm = 0;           // body::NullPoseStature of the shape
  bool scale_warning = false;      // stature outside kMin/MaxPlausibleStatureMm, or shape_at_bound
  bool shape_at_bound = false;     // a fitted coefficient at +-kShapeBoundSd
  std::string key_pose;            // the key pose the best candidate started from ("given")
  double heading_deg = 0;          // BEC.rt of the result
  Footprint footprint;             // of the first frame
  std::vector<CameraFit> cameras;  // the result's fit at the first frame
  double error_px = 0;             // sum over cameras
  double foreground_px = 0;        // sum over cameras
  double mean_iou = 0;
  std::vector<int> shape_frames;  // frames the shape was fitted over
  std::int64_t evaluations = 0;   // model silhouettes scored
  double seconds = 0;
};

// Initialises subject 0 of `capture`. Refuses (InputError) what does not fit before any work: a
// capture that ValidateCapture refuses (without needing an initial pose), a frame outside the
// capture, shape_frames < 1 or more than the capture has; then a frame whose foreground is empty
// in every camera, and one where no two cameras see a person-sized blob in common (the visual
// hull finds nothing).
InitResult Initialize(const io::Capture& capture, const InitOptions& options = {});

// What WriteInitialization did.
struct WriteReport {
  bool wrote_pose = false, wrote_shape = false;
  bool kept_pose = false, kept_shape = false;  // hand-given ones that stayed (no --force)
  std::string shape_file;                      // relative to the capture folder
};

// Whether subject 0 of `capture` has a pose / a shape of its own (given by hand or by an
// earlier run).
bool HasInitialPose(const io::Capture& capture);
bool HasShape(const io::Capture& capture);

// Writes `result` into the capture's capture.toml as subject 0's initial pose (tracking set,
// file units) and shape (a shape file, subject/shape.json, unless the shape was given), keeping
// a pose or shape the capture already has unless `force`. Rewrites only capture.toml and the
// shape file (never the calibrations). Throws InputError when a file cannot be written.
WriteReport WriteInitialization(const io::Capture& capture, const InitResult& result, bool force);

}  // namespace umbra::initialize
