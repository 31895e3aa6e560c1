#include "umbra/eval/silhouette_fit.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "umbra/body/body_model.h"
#include "umbra/observe/foreground.h"
#include "umbra/util/error.h"

namespace umbra::eval {

std::vector<FrameFit> CompareSilhouetteFit(const io::Capture& capture, const io::Motion& truth,
                                           const io::Motion& estimate,
                                           const std::vector<std::string>& cameras, float detail_px,
                                           const std::string& truth_name,
                                           const std::string& estimate_name,
                                           const std::string& segmentation) {
  std::vector<std::string> names = cameras;
  if (names.empty())
    for (const auto& c : capture.cameras) names.push_back(c.name);
  std::vector<int> camera_index;
  for (const auto& n : names) {
    const int c = capture.FindCamera(n);
    if (c < 0) throw InputError("--cameras", "", "the capture has no camera '" + n + "'");
    camera_index.push_back(c);
  }
  const camera::Rig rig = capture.rig.Subset(names, "--cameras");

  // Frames held by both motions and the capture.
  const int first = std::max({capture.first_frame, truth.first_frame, estimate.first_frame});
  const int end =
      std::min({capture.first_frame + capture.frame_count, truth.first_frame + truth.num_frames(),
                estimate.first_frame + estimate.num_frames()});
  if (first >= end)
    throw InputError(estimate_name, "",
                     "shares no frame with " + truth_name + " and the capture (frames " +
                         std::to_string(capture.first_frame) + ".." +
                         std::to_string(capture.first_frame + capture.frame_count - 1) + ")");

  const body::BodyModel truth_model(truth.shape), estimate_model(estimate.shape);
  observe::SilhouetteError truth_error(truth_model, *truth.set, rig, detail_px);
  observe::SilhouetteError estimate_error(estimate_model, *estimate.set, rig, detail_px);
  auto truth_scratch = truth_error.NewScratch();
  auto estimate_scratch = estimate_error.NewScratch();
  body::PartMask all;
  all.set();
  observe::ForegroundSource foreground(capture, camera_index, segmentation);
  std::vector<FrameFit> fits;
  for (int frame = first; frame < end; ++frame) {
    const std::vector<image::Mask> masks = foreground.Read(frame);
    truth_error.SetFrame(masks);
    estimate_error.SetFrame(masks);
    fits.push_back(
        {frame,
         estimate_error.Error(estimate.poses[frame - estimate.first_frame], all, *estimate_scratch),
         truth_error.Error(truth.poses[frame - truth.first_frame], all, *truth_scratch)});
  }
  return fits;
}

std::vector<FrameFit> FitAgainstCapture(const std::filesystem::path& capture_path,
                                        const std::filesystem::path& estimate_motion,
                                        const std::vector<std::string>& cameras,
                                        const std::string& segmentation) {
  const io::Capture capture = io::ReadCapture(capture_path);
  if (capture.groundtruth.motion.empty())
    throw InputError(capture.Resolve("capture.toml").string(), "key groundtruth.motion",
                     "comparing with the truth's silhouettes needs the true motion; this capture "
                     "names none");
  if (!std::filesystem::exists(estimate_motion))
    throw InputError(estimate_motion.string(), "",
                     "missing: the estimate's motion file is needed to draw its silhouettes");
  io::ValidateOptions validate;
  validate.cameras = cameras;
  validate.require_initial_pose = false;
  io::ValidateCapture(capture, validate);
  const std::filesystem::path truth_motion = capture.Resolve(capture.groundtruth.motion);
  return CompareSilhouetteFit(capture, io::ReadMotion(truth_motion),
                              io::ReadMotion(estimate_motion), cameras,
                              observe::SilhouetteError::kDefaultDetailTolerancePx,
                              truth_motion.string(), estimate_motion.string(), segmentation);
}

void AttachSilhouetteFit(const std::vector<FrameFit>& fits, ErrorSummary& summary) {
  std::map<int, const FrameFit*> by_frame;
  for (const FrameFit& f : fits) by_frame[f.frame] = &f;
  for (FrameError& e : summary.frames) {
    const auto it = by_frame.find(e.frame);
    if (it == by_frame.end()) continue;
    e.estimate_px = it->second->estimate_px;
    e.truth_px = it->second->truth_px;
  }
}

FitSummary SummarizeFit(const ErrorSummary& summary, double max_mm) {
  FitSummary c;
  for (const FrameError& e : summary.frames) {
    if (std::isnan(e.estimate_px) || std::isnan(e.truth_px)) continue;
    ++c.fitted_frames;
    c.estimate_px_mean += e.estimate_px;
    c.truth_px_mean += e.truth_px;
    if (!(e.max_mm > max_mm)) continue;
    ++c.frames_above;
    c.search_failures += e.truth_px < e.estimate_px;
  }
  if (c.fitted_frames > 0) {
    c.estimate_px_mean /= c.fitted_frames;
    c.truth_px_mean /= c.fitted_frames;
  }
  return c;
}

nlohmann::json ToJson(const FitSummary& f) {
  return {{"estimate_px_mean", f.estimate_px_mean},
          {"truth_px_mean", f.truth_px_mean},
          {"frames_above_80mm", f.frames_above},
          {"search_failures", f.search_failures}};
}

}  // namespace umbra::eval
