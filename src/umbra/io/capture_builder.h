// Assembling a capture directory from a real recording (umbra capture new; docs/capture-new.md):
// videos or image sequences per camera, calibration files in any format umbra reads, optional
// clips of the empty scene and of a board lying on the floor. It finds the cameras, the image
// size, the frames that actually decode and the common frame range after the cameras' offsets,
// the frame rate, and turns the calibration's world into umbra's (camera/rig_alignment.h),
// refusing rigs that make no sense; the result is a Capture that ReadCapture and
// ValidateCapture accept (without an initial pose: umbra init adds it).
//
// Patterns: "{cam}" stands for the camera name, e.g. "rec/{cam}/video.avi"; a source may also
// be an image sequence, a printf frame pattern as capture.toml allows ("rec/{cam}/%06d.png").
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "umbra/camera/board.h"
#include "umbra/camera/board_calibration.h"
#include "umbra/camera/rig_alignment.h"
#include "umbra/io/capture.h"

namespace umbra::io {

inline constexpr const char* kCamPlaceholder = "{cam}";

bool HasCamPlaceholder(const std::string& pattern);
// Every "{cam}" replaced by `camera`.
std::string SubstituteCam(const std::string& pattern, const std::string& camera);

// The camera names for which `pattern` names something that exists: the path components with
// "{cam}" are matched against the directory entries (the part of the path before them must be
// fixed), and each match whose whole path exists (a file; for a frame pattern, at least one
// frame) is a camera. Natural order (cam2 before cam10). Throws InputError(source, ...) when the
// pattern has no "{cam}" or nothing matches.
std::vector<std::string> DiscoverCameras(const std::string& pattern, const std::string& source);

// "cam2=3" items: camera cam2's frame 3 is shown at the same moment as frame 0 of the cameras
// without an offset. Throws InputError(source, ...) for malformed items or a camera named twice.
std::map<std::string, int> ParseFrameOffsets(const std::vector<std::string>& items,
                                             const std::string& source = "--offset");

// One camera's image source as found on disk.
struct SourceInfo {
  std::string path;  // absolute: a video file or a frame pattern
  bool video = false;
  int first = 0;          // first frame number (0 for videos; the first image's number)
  int frames = 0;         // frames that decode (videos), or consecutive images from `first`
  int header_frames = 0;  // the video header's count (videos), for the report
  double fps = 0.0;       // the video header's rate (0: not known)
  int width = 0;
  int height = 0;
};
// Probes `path` (video: counts its decodable frames; pattern: finds the consecutive run of
// images from the lowest number present and decodes its first and last). Throws InputError
// naming the option and file when nothing usable is there.
SourceInfo ProbeSource(const std::string& path, const std::string& option);

// A board lying still in a clip (video or frame pattern): searched in `frames` frames spread
// over it, the detections merged (camera::MergeStillBoard). `corners` is empty when the board
// was found in none. Throws InputError(option, ...) when the clip cannot be read or the board
// moves.
struct ClipBoard {
  std::string clip;  // absolute path
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector2d> corners;
  int detections = 0;
  int searched = 0;
  std::string method;  // camera::BoardDetection::method of the first detection
};
ClipBoard FindStillBoard(const std::string& clip, const camera::BoardSpec& board,
                         const std::string& option, int frames = 3);

// Every `step`-th frame of a clip where a (moving) board is found, for intrinsics. `progress`
// (optional) gets (frames searched, frames to search).
struct ClipViews {
  std::string clip;
  int width = 0;
  int height = 0;
  int searched = 0;
  std::vector<int> frames;  // frame indices of the views
  std::vector<std::vector<Eigen::Vector2d>> views;
};
ClipViews FindBoardViews(const std::string& clip, const camera::BoardSpec& board,
                         const std::string& option, int step,
                         const std::function<void(int, int)>& progress = {});

struct CaptureNewOptions {
  std::string video;        // --video PATTERN (required)
  std::string calibration;  // --calibration PATTERN or one whole-rig file/folder (required)
  std::string background;   // --background PATTERN (optional)
  std::vector<std::string> cameras;        // --cameras; empty: discovered from --video
  std::optional<double> fps;               // --fps
  std::map<std::string, int> offsets;      // --offset cam=k
  std::string board_video;                 // --board-video PATTERN (optional)
  std::optional<camera::BoardSpec> board;  // --board (required with board_video)
  // With a board whose squares the calibration measures off by more than the tolerance:
  // rescale the world by the board instead of refusing.
  bool fix_scale = false;
  // |measured / true - 1| of the board's squares above which the calibration's metric scale is
  // called wrong (docs/calibration.md explains the 5 %).
  double scale_tolerance = 0.05;
  std::function<void(const std::string&)> progress;  // optional progress messages
};

struct CaptureNewReport {
  Capture capture;                      // root empty; calibration paths "calibration/<cam>.xml"
  std::vector<SourceInfo> sources;      // per camera, capture camera order
  std::vector<SourceInfo> backgrounds;  // per camera when a background was given
  camera::RigAlignment alignment;
  // With a board: where each camera found it, and its triangulation in the calibration world.
  std::vector<std::string> board_camera_names;
  std::vector<ClipBoard> board_cameras;
  std::optional<camera::TriangulatedBoard> board;
  double board_scale_error = 0.0;  // measured / true - 1 (after any unit change), with a board
  bool scale_verified = false;     // a board checked the metric scale
  std::vector<std::string> warnings;
};

// Everything `umbra capture new` does except writing. Throws InputError (the CLI's exit code 2)
// saying what is wrong and what to do.
CaptureNewReport BuildCapture(const CaptureNewOptions& options);

// Writes the capture to `dir` (capture.toml, calibration/<cam>.xml) and reads it back through
// ReadCapture and ValidateCapture (without requiring an initial pose). Returns the capture read.
Capture WriteNewCapture(const CaptureNewReport& report, const std::filesystem::path& dir);

}  // namespace umbra::io
