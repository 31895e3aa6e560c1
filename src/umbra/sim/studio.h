// The capture studio: simulated recordings with ground truth (thesis 4.6.1), written as capture
// directories (io/capture.h, docs/capture-format.md) that `umbra track` reads like real ones.
//
// A Studio turns a motion (a BVH retargeted onto the `tracking` set, an umbra motion file, or a
// builtin motion) and a subject shape into per-camera images of a rig:
//  * clean: binary silhouettes of the true body, the thesis's perfect model projections I_P*;
//  * realistic: colour images the tracker must segment itself: a clothed subject of a random
//    shape, region colours and Lambertian light, a textured room with furniture, a soft cast
//    shadow, sensor noise, slow gain drift and JPEG compression;
// plus optional layers (a static occluder, a dynamic object, a second person), a background
// clip per camera and the ground truth (joints CSV, motion file, silhouettes, labels).
// Every random choice derives from the seed: the same options give byte-identical files.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "umbra/body/skeleton.h"
#include "umbra/camera/calibration_io.h"
#include "umbra/camera/rig.h"
#include "umbra/io/capture.h"
#include "umbra/io/motion_file.h"
#include "umbra/sim/rig_presets.h"

namespace umbra::sim {

struct StudioOptions {
  // A BVH file, an umbra motion file (.json) or "builtin:NAME" (builtin_motion.h).
  std::string motion = "builtin:walk-circle";
  // A rig preset (rig_presets.h) or a calibration file/folder camera::ReadRig reads.
  std::string rig = "thesis-low3";
  int frames = -1;  // number of frames; < 0: all (builtin motions: one natural cycle)
  int start = 0;    // first frame of the (resampled) motion
  double fps = 25.0;
  std::uint64_t seed = 1;
  // "mean-male", "mean-female", "ansur:<subjectid>", "random", "random-male", "random-female"
  // or "motion" (the motion file's own shape). Empty: mean-male for clean, random for realistic.
  std::string subject;
  std::filesystem::path ansur_dir;              // for ansur:<id>; empty: DefaultAnsurDir()
  std::string realism = "clean";                // "clean" or "realistic"
  std::optional<camera::ImageSize> resolution;  // presets only
  std::string occluder = "none";                // "none", "table", "chair"
  std::string dynamic = "none";                 // "none", "door", "box"
  bool second_person = false;
  // People in the scene (1-3, thesis 5.3.4): every one is a subject of the capture (named
  // person1, person2, ...) with ground truth of its own. The others replay the motion of the first
  // (on their own body shape and clothes), turned and shifted so that they walk past and around
  // each other: person2 the other way along a line beside the first's path, person3 across it.
  int people = 1;
  int background_frames = 30;
  // The shape written as the tracker's starting shape: "true" (the subject's true shape) or
  // "mean" (the mean shape of the subject's sex).
  std::string start_shape = "true";
  std::string generator;  // recorded in capture.toml (e.g. the command line)
  // Called with (done, total) while retargeting and while writing frames.
  std::function<void(const std::string& stage, int done, int total)> progress;
};

struct StudioSummary {
  std::filesystem::path capture;  // the capture.toml written
  int frames = 0;
  int cameras = 0;
  int width = 0, height = 0;
  std::string subject;  // how the subject shape was chosen
  double stature_mm = 0;
  Volume volume;
  double view_margin_px = 0;  // smallest distance of the volume to an image border
  std::string realism;        // clean or realistic
  double setup_seconds = 0;   // loading the motion, sizing the volume, building the scene
  double write_seconds = 0;   // rendering and writing the frames
  std::vector<std::string> warnings;
};

// capture, frames, cameras, image_size, realism, subject, stature_mm, volume_min_mm,
// volume_max_mm, view_margin_px, setup_s, write_s, frames_per_s, warnings.
nlohmann::json ToJson(const StudioSummary& summary);

// One rendered camera view.
struct StudioView {
  cv::Mat image;       // clean: CV_8U 0/255; realistic: CV_8UC3 BGR (before JPEG)
  cv::Mat labels;      // CV_8U, Label values (raster.h)
  cv::Mat silhouette;  // CV_8U 0/255: what an ideal segmentation finds (subject, second person,
                       // dynamic object where visible)
};

class Studio {
 public:
  // Loads the motion and subject, sizes the capture volume, builds the rig and the scene. Throws
  // InputError naming the option for anything wrong (unknown preset or motion, missing ANSUR
  // data, bad resolution, ...), before anything is written.
  explicit Studio(const StudioOptions& options);
  ~Studio();
  Studio(const Studio&) = delete;
  Studio& operator=(const Studio&) = delete;

  const StudioOptions& options() const;
  const camera::Rig& rig() const;
  // The true motion (tracking set or the motion file's set), frames [start, start + frames).
  const io::Motion& truth() const;
  const Volume& volume() const;
  int num_frames() const;
  // The capture description that Write() writes (paths relative to the capture folder).
  const io::Capture& capture() const;

  // The true joint points of frame `index` (0 .. num_frames() - 1), mm, world, of person
  // `person` (0 = the first subject).
  std::array<Eigen::Vector3d, body::kNumJointPoints> TrueJoints(int index, int person = 0) const;
  // The true motion of person `person` (0: truth()).
  const io::Motion& PersonTruth(int person) const;
  // Renders frame `index` for camera `camera`. Thread-safe.
  StudioView Render(int index, int camera) const;
  // Frame `index` (0 .. background_frames - 1) of the empty scene's clip. Thread-safe.
  StudioView RenderBackground(int index, int camera) const;

  // Writes the capture directory `out` (created; an existing folder must be empty or hold a
  // previous capture, whose files are replaced). Throws InputError on write errors.
  StudioSummary Write(const std::filesystem::path& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Simulate = Studio(options).Write(out).
StudioSummary Simulate(const StudioOptions& options, const std::filesystem::path& out);

// ../shared/data/anthropometry next to the repository ($UMBRA_SHARED_DIR/data/anthropometry
// first, then relative to the working directory and to this source tree). Returns the first that
// exists, or the first candidate when none does.
std::filesystem::path DefaultAnsurDir();

}  // namespace umbra::sim
