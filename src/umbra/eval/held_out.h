// The held-out camera check: a real recording has no true joints, but a camera that tracking
// did not use is an independent observation. The tracked body, rendered into it, should cover
// the person that camera sees: the intersection over union (IoU) of the model silhouette and
// the camera's foreground, frame by frame, measures that without any ground truth.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "umbra/io/capture.h"
#include "umbra/io/motion_file.h"

namespace umbra::eval {

struct HeldOutFrame {
  int frame;
  double iou;  // intersection_px / (model_px + foreground_px - intersection_px); NaN when both
               // are empty (nothing to compare)
  std::int64_t model_px;
  std::int64_t foreground_px;
  std::int64_t intersection_px;
};

struct HeldOutOptions {
  std::string camera;  // the camera to check
  // The background subtraction of a colour capture (image::MakeSegmenter); empty: the default.
  // Clean and silhouette captures need none and ignore it.
  std::string segmentation;
  // Cameras the tracking run used (its run.json), to note when `camera` was one of them.
  std::vector<std::string> tracking_cameras;
};

struct HeldOutResult {
  std::string camera;
  std::vector<HeldOutFrame> frames;
  double iou_mean = 0;   // over the frames with an IoU (NaN when none has one)
  double iou_min = 0;    // the lowest of them (NaN when none)
  int worst_frame = -1;  // its frame number
  int scored_frames = 0;
  bool used_by_tracking = false;  // `camera` is one of HeldOutOptions::tracking_cameras
};

// Renders every frame that `motion` shares with `capture` into the capture's camera
// options.camera (every slice of the motion's own shape, thesis 4.3) and compares it with that
// camera's foreground. Throws InputError for an unknown camera (listing the known ones), a
// motion that shares no frame with the capture, and an unknown segmentation. `motion_name`
// names the motion in errors.
HeldOutResult HeldOutIoU(const io::Capture& capture, const io::Motion& motion,
                         const HeldOutOptions& options,
                         const std::string& motion_name = "--motion");

// The cameras a tracking run used, from the run.json next to `motion_path` (empty when there is
// none, e.g. for a motion not written by umbra track).
std::vector<std::string> TrackingCameras(const std::filesystem::path& motion_path);

// The result as `umbra eval --camera --json` prints it: camera, frames, scored_frames, iou_mean,
// iou_min, worst_frame (null where there is no IoU), used_by_tracking.
nlohmann::json ToJson(const HeldOutResult& result);

// `frame,iou,model_px,foreground_px,intersection_px`.
void WriteHeldOutCsv(const std::filesystem::path& path, const HeldOutResult& result);
// IoU over the frames, with its mean, as a PNG.
void WriteHeldOutPlot(const std::filesystem::path& path, const HeldOutResult& result);

}  // namespace umbra::eval
