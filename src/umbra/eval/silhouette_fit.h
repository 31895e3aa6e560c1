// How well the estimated and the true poses explain a capture's silhouettes: the shape error
// (Eq. 4.26) of each, frame by frame. It tells the two ways a tracker goes wrong apart. Where
// the truth scores lower than the estimate, the search missed a better pose that the
// observation model would have preferred; where the estimate scores as low or lower, the
// silhouettes cannot tell the two poses apart, and no search on them could.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "umbra/eval/joint_error.h"
#include "umbra/image/segmenter.h"
#include "umbra/io/capture.h"
#include "umbra/io/motion_file.h"
#include "umbra/observe/silhouette_error.h"

namespace umbra::eval {

struct FrameFit {
  int frame;
  double estimate_px;  // COUNT(XOR) summed over the cameras, the estimate's pose and shape
  double truth_px;     // the same for the true pose and shape
};

// Both motions' poses at the frames they share with each other and with the capture, scored
// against the capture's foreground (clean images, silhouettes, or background subtraction of a
// colour capture, as umbra track does) in the cameras named by `cameras` (empty: all), at the
// renderer's level of detail `detail_px`, a colour capture segmented by the method
// `segmentation` (image::MakeSegmenter). Each motion is drawn with its own shape. Throws
// InputError (naming `truth_name` / `estimate_name`) when they share no frame of the capture,
// and for a camera the capture does not have.
std::vector<FrameFit> CompareSilhouetteFit(
    const io::Capture& capture, const io::Motion& truth, const io::Motion& estimate,
    const std::vector<std::string>& cameras = {},
    float detail_px = observe::SilhouetteError::kDefaultDetailTolerancePx,
    const std::string& truth_name = "truth", const std::string& estimate_name = "estimate",
    const std::string& segmentation = image::kDefaultSegmentation);

// CompareSilhouetteFit for `umbra eval --capture`: reads the capture (checked as umbra track
// does, without needing an initial pose), its true motion (capture.toml's groundtruth.motion)
// and the estimate's motion file. Throws InputError naming the file and what is missing.
std::vector<FrameFit> FitAgainstCapture(
    const std::filesystem::path& capture_path, const std::filesystem::path& estimate_motion,
    const std::vector<std::string>& cameras = {},
    const std::string& segmentation = image::kDefaultSegmentation);

// Copies the fits into the summary's frames of the same number (FrameError::estimate_px and
// truth_px); frames without a fit keep NaN.
void AttachSilhouetteFit(const std::vector<FrameFit>& fits, ErrorSummary& summary);

// The fits of a summary: the mean shape errors over the frames that have one, and of the frames
// whose maximum joint error exceeds `max_mm`, how many there are and how many of those the truth
// fits better than the estimate (search failures; a tie is none). Frames without a fit are not
// counted.
struct FitSummary {
  int fitted_frames = 0;
  double estimate_px_mean = 0;
  double truth_px_mean = 0;
  int frames_above = 0;
  int search_failures = 0;
};
FitSummary SummarizeFit(const ErrorSummary& summary, double max_mm);

// estimate_px_mean, truth_px_mean, frames_above_80mm (above `max_mm` of SummarizeFit),
// search_failures.
nlohmann::json ToJson(const FitSummary& summary);

}  // namespace umbra::eval
