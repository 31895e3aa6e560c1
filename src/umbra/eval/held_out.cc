#include "umbra/eval/held_out.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "umbra/body/kinematics.h"
#include "umbra/image/image_file.h"
#include "umbra/image/mask.h"
#include "umbra/image/segmenter.h"
#include "umbra/io/run_files.h"
#include "umbra/observe/foreground.h"
#include "umbra/render/silhouette.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::eval {

HeldOutResult HeldOutIoU(const io::Capture& capture, const io::Motion& motion,
                         const HeldOutOptions& options, const std::string& motion_name) {
  const camera::Camera& camera = capture.rig.Get(options.camera, "--camera");
  const int c = capture.FindCamera(options.camera);
  const int first = std::max(capture.first_frame, motion.first_frame);
  const int end =
      std::min(capture.first_frame + capture.frame_count, motion.first_frame + motion.num_frames());
  if (first >= end)
    throw InputError(motion_name, "",
                     "shares no frame with the capture: the motion holds frames " +
                         std::to_string(motion.first_frame) + ".." +
                         std::to_string(motion.first_frame + motion.num_frames() - 1) +
                         ", the capture " + std::to_string(capture.first_frame) + ".." +
                         std::to_string(capture.first_frame + capture.frame_count - 1));

  if (!options.segmentation.empty())
    image::CheckSegmentationMethod(options.segmentation, "--segmentation");

  HeldOutResult result;
  result.camera = options.camera;
  result.used_by_tracking =
      std::find(options.tracking_cameras.begin(), options.tracking_cameras.end(), options.camera) !=
      options.tracking_cameras.end();

  const body::BodyModel model(motion.shape);
  body::PoseState state(model);
  const render::SilhouetteRenderer renderer(model.surface(), 0.0f);  // every slice
  render::RenderScratch scratch;
  image::RowSpans spans;
  observe::ForegroundSource foreground(
      capture, {c},
      options.segmentation.empty() ? image::kDefaultSegmentation : options.segmentation);
  double iou_sum = 0;
  for (int frame = first; frame < end; ++frame) {
    state.Update(motion.set->ToAngles(motion.poses[frame - motion.first_frame]));
    renderer.Render(camera, state.WorldVertices(), body::PartMask().set(), scratch, &spans);
    const image::Mask model_mask = image::Mask::FromSpans(spans);
    const image::Mask observed = foreground.Read(frame).front();
    HeldOutFrame f;
    f.frame = frame;
    f.model_px = model_mask.Count();
    f.foreground_px = observed.Count();
    f.intersection_px = image::CountAnd(model_mask, observed);
    const std::int64_t union_px = f.model_px + f.foreground_px - f.intersection_px;
    f.iou = union_px > 0 ? static_cast<double>(f.intersection_px) / static_cast<double>(union_px)
                         : std::numeric_limits<double>::quiet_NaN();
    if (union_px > 0) {
      iou_sum += f.iou;
      if (result.scored_frames == 0 || f.iou < result.iou_min) {
        result.iou_min = f.iou;
        result.worst_frame = frame;
      }
      ++result.scored_frames;
    }
    result.frames.push_back(f);
  }
  if (result.scored_frames > 0) {
    result.iou_mean = iou_sum / result.scored_frames;
  } else {
    result.iou_mean = result.iou_min = std::numeric_limits<double>::quiet_NaN();
  }
  return result;
}

nlohmann::json ToJson(const HeldOutResult& r) {
  auto number = [](double v) { return std::isnan(v) ? nlohmann::json() : nlohmann::json(v); };
  return {{"camera", r.camera},
          {"frames", r.frames.size()},
          {"scored_frames", r.scored_frames},
          {"iou_mean", number(r.iou_mean)},
          {"iou_min", number(r.iou_min)},
          {"worst_frame", r.worst_frame >= 0 ? nlohmann::json(r.worst_frame) : nlohmann::json()},
          {"used_by_tracking", r.used_by_tracking}};
}

std::vector<std::string> TrackingCameras(const std::filesystem::path& motion_path) {
  const std::filesystem::path run = motion_path.parent_path() / "run.json";
  if (!std::filesystem::exists(run)) return {};
  const nlohmann::json settings = io::ReadRunSettings(run);
  std::vector<std::string> cameras;
  const auto it = settings.find("cameras");
  if (it == settings.end() || !it->is_array()) return cameras;
  for (const auto& name : *it)
    if (name.is_string()) cameras.push_back(name.get<std::string>());
  return cameras;
}

void WriteHeldOutCsv(const std::filesystem::path& path, const HeldOutResult& result) {
  std::string text = "frame,iou,model_px,foreground_px,intersection_px\n";
  char row[160];
  for (const HeldOutFrame& f : result.frames) {
    std::snprintf(row, sizeof row, "%d,%s,%lld,%lld,%lld\n", f.frame,
                  std::isnan(f.iou) ? "nan" : std::to_string(f.iou).c_str(),
                  static_cast<long long>(f.model_px), static_cast<long long>(f.foreground_px),
                  static_cast<long long>(f.intersection_px));
    text += row;
  }
  WriteFileAtomically(path, text);
}

void WriteHeldOutPlot(const std::filesystem::path& path, const HeldOutResult& result) {
  constexpr int kW = 900, kH = 420, kLeft = 70, kRight = 20, kTop = 40, kBottom = 50;
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  const int n = static_cast<int>(result.frames.size());
  auto px = [&](int i) { return kLeft + (n > 1 ? i * (kW - kLeft - kRight) / (n - 1) : 0); };
  auto py = [&](double v) {
    return kTop + static_cast<int>(std::lround((1.0 - v) * (kH - kTop - kBottom)));
  };
  const cv::Scalar grey(200, 200, 200), black(0, 0, 0), blue(200, 110, 30), red(60, 60, 220);
  for (int k = 0; k <= 5; ++k) {
    const double v = k / 5.0;
    cv::line(img, {kLeft, py(v)}, {kW - kRight, py(v)}, grey, 1);
    char tick[16];
    std::snprintf(tick, sizeof tick, "%.1f", v);
    cv::putText(img, tick, {20, py(v) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  cv::line(img, {kLeft, kTop}, {kLeft, kH - kBottom}, black, 1);
  cv::line(img, {kLeft, kH - kBottom}, {kW - kRight, kH - kBottom}, black, 1);
  if (result.scored_frames > 0)
    cv::line(img, {kLeft, py(result.iou_mean)}, {kW - kRight, py(result.iou_mean)}, red, 1,
             cv::LINE_AA);
  for (int i = 0; i < n; ++i) {
    if (std::isnan(result.frames[i].iou)) continue;
    if (i + 1 < n && !std::isnan(result.frames[i + 1].iou))
      cv::line(img, {px(i), py(result.frames[i].iou)}, {px(i + 1), py(result.frames[i + 1].iou)},
               blue, 2, cv::LINE_AA);
    else
      cv::circle(img, {px(i), py(result.frames[i].iou)}, 2, blue, cv::FILLED, cv::LINE_AA);
  }
  if (n > 0) {
    cv::putText(img, std::to_string(result.frames.front().frame), {kLeft - 5, kH - kBottom + 20},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
    cv::putText(img, std::to_string(result.frames.back().frame),
                {kW - kRight - 30, kH - kBottom + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1,
                cv::LINE_AA);
  }
  cv::putText(img, "frame", {kW / 2 - 20, kH - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
              cv::LINE_AA);
  char title[200];
  std::snprintf(title, sizeof title,
                "IoU of the model with the foreground of %s%s: mean %.3f (red) over %d frames",
                result.camera.c_str(), result.used_by_tracking ? " (used by tracking)" : "",
                result.iou_mean, result.scored_frames);
  cv::putText(img, title, {kLeft, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
  image::WriteImageAtomically(path, img);
}

}  // namespace umbra::eval
