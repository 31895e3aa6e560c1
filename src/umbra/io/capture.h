// Capture directories: the one description of a recording, real or simulated (docs/capture-
// format.md). A capture is a folder holding `capture.toml` (frame rate, frame range, image
// size, cameras with calibration files and image sources, scene layers, subjects with shape and
// initial pose, ground truth paths) next to the files it names; every path in it is relative to
// that folder.
//
// ReadCapture parses and checks the file itself (unknown keys, wrong types, inconsistent values)
// and loads the calibrations and shapes; ValidateCapture then checks that the recording fits
// before any work starts (every frame present, image sizes matching the calibration, requested
// cameras known, an initial pose given). Both throw umbra::InputError naming the file, the key
// (or camera and frame) and what was expected. FrameSource reads the frames, from image files
// or videos.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <vector>

#include "umbra/body/body_model.h"
#include "umbra/camera/rig.h"

namespace umbra::io {

inline constexpr const char* kCaptureFormat = "umbra-capture";
inline constexpr int kCaptureVersion = 1;

// An oriented box standing on or above the floor: centre (mm, world), full size along its own
// x, y, z axes (mm) and a rotation of yaw_deg about the world z axis.
struct CaptureBox {
  std::string name;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double yaw_deg = 0.0;
};

// The moving object layer. "door": a panel of `size` (width, thickness, height) hinged at
// `hinge` (floor point of the hinge axis), at yaw closed_yaw_deg + swing_deg * (1 - cos(2 pi t /
// period_s)) / 2. "box": a box of `size` carried in the frame of body part `attached_to`, its
// centre at `offset` in that part's frame.
struct DynamicObject {
  std::string type = "none";  // "none", "door" or "box"
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Vector3d hinge = Eigen::Vector3d::Zero();   // door
  double closed_yaw_deg = 0.0;                       // door
  double swing_deg = 0.0;                            // door
  double period_s = 0.0;                             // door
  std::string attached_to;                           // box: part name, e.g. "HAR"
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // box
};

struct SceneLayers {
  double floor_z = 0.0;
  // Direction towards the light (unit vector, world); zero when unknown.
  Eigen::Vector3d light_direction = Eigen::Vector3d::Zero();
  // Static occluder (thesis 5.2 blocking layer): its kind and true 3D boxes; the per-camera
  // blocking polygons are in CaptureCamera::blocking.
  std::string occluder = "none";  // "none", "table", "chair" (or a free name for real scenes)
  std::vector<CaptureBox> occluder_boxes;
  DynamicObject dynamic;
  // A second person walking through; `motion` is its motion file (ground truth) or empty.
  bool second_person = false;
  std::string second_person_motion;
  // Other static furniture (never between a camera and the capture volume).
  std::vector<CaptureBox> furniture;
};

struct CaptureCamera {
  std::string name;
  // Calibration file: an OpenCV FileStorage file for this camera, or any file camera::ReadRig
  // reads holding a camera of this name.
  std::string calibration;
  // Image source: a printf pattern with one integer conversion, replaced by the frame number
  // (e.g. "images/cam1/%06d.png"), or a video file whose first frame is frame `first_frame`.
  std::string images;
  std::string silhouettes;  // optional 0/255 masks of the foreground (same numbering)
  std::string labels;       // optional per-pixel label images (ground truth of simulations)
  std::string background;   // optional clip of the empty scene, numbered 0..background_frames-1
  int background_frames = 0;
  // Synchronisation: capture frame f shows this camera's frame f + frame_offset (for `images`
  // only; silhouettes and labels are numbered by capture frame). A pattern is filled with
  // f + frame_offset; a video's frames are numbered from `first_frame` (its first frame is
  // frame first_frame), so capture frame f is its frame index f - first_frame + frame_offset.
  int frame_offset = 0;
  // The number of frames the `images` resp. `background` video decodes to (not its header's
  // count, which can be larger), when known (0: not known, ValidateCapture counts them).
  int images_decoded_frames = 0;
  int background_decoded_frames = 0;
  // The file the calibration was made from, when `calibration` is a converted copy (capture new).
  std::string original_calibration;
  // Blocking polygons in pixels (thesis 5.2, I_B): image regions hidden by static occluders.
  std::vector<std::vector<Eigen::Vector2d>> blocking;
};

struct CaptureSubject {
  std::string name = "subject";
  // The shape the tracker starts from: a shape file (WriteShapeFile; relative path) or, when
  // `shape_file` is empty, inline in capture.toml. `shape` holds it after reading.
  std::string shape_file;
  std::optional<body::Shape> shape;
  // Initial pose of the first frame: a parameter set name and values in file units (mm, deg,
  // q), as in motion files. Empty set name: no initial pose.
  std::string initial_set;
  Eigen::VectorXd initial_values;  // file units
};

struct CaptureGroundTruth {
  std::string joints;  // joint CSV (joint_track.h) of the subject
  std::string motion;  // motion file (motion_file.h) of the subject
  std::string shape;   // the shape the subject was rendered with (shape file)
  std::string notes;   // free text, e.g. how the rendered surface differs from `shape`
};

// How the cameras' calibration files were made from the originals (umbra capture new): umbra's
// world = scale * rotation * original world + translation. Informative; the calibration files
// the capture names are already in umbra's world.
struct CaptureCalibrationNote {
  bool present = false;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;
  std::string floor;  // where the floor came from, e.g. "board" or "calibration z = 0"
  std::string notes;  // free text: what was turned, measured, checked
};

struct Capture {
  std::filesystem::path root;  // the folder holding capture.toml (set by ReadCapture)
  int version = kCaptureVersion;
  double fps = 25.0;
  int first_frame = 0;  // number of the first frame (image patterns are filled with it)
  int frame_count = 0;
  int width = 0;  // image size of every camera
  int height = 0;
  std::string realism = "real";  // "clean", "realistic" (simulations) or "real"
  std::uint64_t seed = 0;
  std::string generator;        // free text: what wrote the capture
  std::string rig_calibration;  // optional whole-rig calibration file (e.g. Pose2Sim Calib.toml)
  std::vector<CaptureCamera> cameras;
  camera::Rig rig;                          // the cameras' calibrations, in camera order
  CaptureCalibrationNote calibration_note;  // [calibration]
  SceneLayers scene;
  std::vector<CaptureSubject> subjects;
  CaptureGroundTruth groundtruth;

  // `relative` resolved against `root` (absolute paths are kept).
  std::filesystem::path Resolve(const std::string& relative) const;
  // Index of the camera called `name`, or -1.
  int FindCamera(const std::string& name) const;
};

// Reads `path`: a capture folder or its capture.toml. Checks the file and loads the calibrations
// (image size must match) and subject shapes. Throws InputError naming the file and key.
Capture ReadCapture(const std::filesystem::path& path);

// Writes `dir`/capture.toml from `capture`, plus each camera's calibration (OpenCV XML, from
// capture.rig, at camera.calibration unless that file is also the rig file), the rig file
// (Pose2Sim TOML) when rig_calibration is set, and the subjects' shape files. Image files are
// the caller's. Deterministic: the same capture gives the same bytes. Throws InputError when a
// file cannot be written or the capture is inconsistent (camera count != rig size).
void WriteCapture(const Capture& capture, const std::filesystem::path& dir);
// The capture.toml text WriteCapture writes into `dir` (nothing else is written), for callers
// that update capture.toml alone, such as umbra init. Throws InputError as WriteCapture.
std::string CaptureToml(const Capture& capture, const std::filesystem::path& dir);

// The number of frames a video file actually decodes to, by grabbing through it (headers of
// some AVI files count frames that do not decode). Throws InputError naming the file when it
// cannot be opened.
int CountVideoFrames(const std::filesystem::path& video);

struct ValidateOptions {
  // Cameras the run will use (e.g. a --cameras option); each must exist. Empty: all.
  std::vector<std::string> cameras;
  std::string cameras_source = "--cameras";  // named in the error
  bool require_initial_pose = true;
  // Every image of the frame range exists; for a video, the frames it decodes to (the
  // camera's *_decoded_frames when given, else counted) cover the range.
  bool check_frames = true;
  bool check_image_size = true;  // first and last image of each camera match the calibration
  bool check_optional = true;    // the same for silhouettes, labels and background clips
};

// Refuses a capture that does not fit, before any work starts. Throws InputError.
void ValidateCapture(const Capture& capture, const ValidateOptions& options = {});

// A printf-style frame pattern: exactly one integer conversion (%d, %i or %u with optional
// 0/- flags and width), "%%" for a literal percent. Returns false for anything else.
bool IsFramePattern(const std::string& pattern);
// The pattern filled with `frame`. Throws InputError(source = pattern) when it is not a valid
// pattern.
std::string FormatFramePath(const std::string& pattern, int frame);

// Reads an image file whole and decodes it with cv::imdecode `flags`. A JPEG or PNG cut short
// (OpenCV would decode it partly, grey below the cut, with only a warning on stderr) throws
// InputError(path, where); a file that is missing or no image gives an empty Mat.
cv::Mat ReadImageFile(const std::filesystem::path& path, const std::string& where,
                      int flags = cv::IMREAD_UNCHANGED);

// Shape files: {"format": "umbra-shape", "version": 1, "lengths_mm": [43 values],
// "slice_scales_mm": [6 per slice]}. ReadShapeFile also accepts a motion file (its shape).
// Throws InputError naming the file and key.
void WriteShapeFile(const std::filesystem::path& path, const body::Shape& shape);
body::Shape ReadShapeFile(const std::filesystem::path& path);

// Frames of a capture, read from image files or videos. Not thread-safe (videos keep a read
// position); sequential reading of a video is fastest.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The image of frame number `frame` (first_frame ..; background clips: 0 ..) from camera
  // index `camera`, as stored (cv::IMREAD_UNCHANGED for images; BGR for videos). Throws
  // InputError naming the file (and frame) when it is missing or cannot be decoded.
  virtual cv::Mat Read(int frame, int camera) = 0;
  virtual int num_cameras() const = 0;
};

enum class CaptureStream { kImages, kSilhouettes, kLabels, kBackground };

// A FrameSource for one stream of every camera. Throws InputError when a camera lacks the
// stream.
std::unique_ptr<FrameSource> OpenFrameSource(const Capture& capture,
                                             CaptureStream stream = CaptureStream::kImages);

}  // namespace umbra::io
