// `umbra segment`: the foreground masks of a colour capture as files, a contact sheet to look
// at them, and their agreement with the ground-truth silhouettes where the capture has them
// (simulations). The masks are exactly the ones umbra track uses (ForegroundSource).
//
// Output folder (every file written atomically):
//   masks/<camera>/%06d.png  0/255 mask per camera and frame number
//   contact_sheet.png        sampled frames (rows) x cameras (columns): the image, the mask
//                            tinted over it with its outline, the true outline when known
//   segment.json             the summary below
//   iou.csv                  frame,camera,iou (with ground truth)
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "umbra/image/segmenter.h"
#include "umbra/io/capture.h"

namespace umbra::observe {

struct SegmentCaptureOptions {
  std::string method = image::kDefaultSegmentation;
  image::SegmenterOptions segmenter;
  std::vector<std::string> cameras;  // empty: all
  int frames = -1;                   // from the capture's first frame; < 0: all
  int sheet_rows = 6;                // sampled frames on the contact sheet
  int sheet_cell_width = 322;        // pixels per cell (images are scaled to it)
};

struct CameraSegmentation {
  std::string name;
  // With ground truth: intersection over union with the true silhouette, mean and worst frame
  // (a frame where both are empty counts as 1).
  double iou_mean = 0, iou_min = 0;
  double foreground_fraction = 0;  // mean share of the image segmented as foreground
  // Mean share of the foreground in its largest connected component (the person, on a clean
  // mask), and the mean share of the foreground outside that component's bounding box
  // enlarged by 10 % on each side (clutter away from the person).
  double largest_component_share = 0;
  double outside_main_box = 0;
  double seconds = 0;  // time spent segmenting (not reading or writing)
};

struct SegmentCaptureSummary {
  std::string method;
  int frames = 0;
  int first_frame = 0;
  bool has_truth = false;
  double iou_mean = 0;  // mean over cameras (and frames) with ground truth
  std::vector<CameraSegmentation> cameras;
  std::filesystem::path out, contact_sheet;
};

// Segments frames first_frame.. of `capture` (checked by io::ValidateCapture for the cameras
// named) into `out`. Refuses, before any work: an `out` inside the capture folder (named
// `out_source`; a capture is never written into), a capture that is not a colour capture with
// background clips, an unknown method or camera, and frames < 1 when given. `progress` gets
// (done, total) frames.
SegmentCaptureSummary SegmentCapture(const io::Capture& capture, const std::filesystem::path& out,
                                     const SegmentCaptureOptions& options,
                                     const std::function<void(int, int)>& progress = {},
                                     const std::string& out_source = "--out");

}  // namespace umbra::observe
