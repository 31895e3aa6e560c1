#include "umbra/observe/segment_capture.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

#include "umbra/image/components.h"
#include "umbra/image/image_file.h"
#include "umbra/observe/foreground.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::observe {
namespace {

namespace fs = std::filesystem;

// Whether `inner` is `outer` or lies inside it (both made absolute and normalised; symbolic
// links resolved where the path exists).
bool IsInside(const fs::path& inner, const fs::path& outer) {
  const fs::path a = fs::weakly_canonical(fs::absolute(inner));
  const fs::path b = fs::weakly_canonical(fs::absolute(outer));
  auto ai = a.begin();
  for (auto bi = b.begin(); bi != b.end(); ++bi, ++ai) {
    if (bi->empty()) continue;  // a trailing separator
    if (ai == a.end() || *ai != *bi) return false;
  }
  return true;
}

double Iou(const image::Mask& a, const image::Mask& b) {
  const int64_t inter = image::CountAnd(a, b);
  const int64_t uni = a.Count() + b.Count() - inter;
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

// A camera image as BGR 8-bit for drawing.
cv::Mat AsBgr(const cv::Mat& image) {
  cv::Mat bgr = image;
  if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  if (image.channels() == 4) cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
  if (bgr.depth() != CV_8U) bgr.convertTo(bgr, CV_8U);
  return bgr;
}

// One contact sheet cell: the image, the mask tinted magenta with a yellow outline, the true
// silhouette's outline in green, and a caption.
cv::Mat Cell(const cv::Mat& image, const image::Mask& mask, const image::Mask* truth,
             const std::string& caption, int width) {
  cv::Mat cell = AsBgr(image).clone();
  const cv::Mat m = mask.ToMat();
  cv::Mat tinted = cell.clone();
  tinted.setTo(cv::Scalar(255, 0, 255), m);
  cv::addWeighted(cell, 0.55, tinted, 0.45, 0, cell);
  std::vector<std::vector<cv::Point>> contours;
  if (truth) {
    cv::findContours(truth->ToMat(), contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
    cv::drawContours(cell, contours, -1, cv::Scalar(0, 255, 0), 1);
  }
  cv::findContours(m, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  cv::drawContours(cell, contours, -1, cv::Scalar(0, 255, 255), 1);
  const double scale = static_cast<double>(width) / cell.cols;
  cv::Mat out;
  cv::resize(cell, out, cv::Size(width, static_cast<int>(std::lround(cell.rows * scale))), 0, 0,
             cv::INTER_AREA);
  cv::rectangle(out, {0, 0}, {out.cols, 18}, cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(out, caption, {4, 13}, cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  return out;
}

struct Accumulator {
  double iou_sum = 0, iou_min = 1, fg_sum = 0, largest_sum = 0, outside_sum = 0, seconds = 0;
  int frames = 0, frames_with_fg = 0;
};

}  // namespace

SegmentCaptureSummary SegmentCapture(const io::Capture& capture, const fs::path& out,
                                     const SegmentCaptureOptions& options,
                                     const std::function<void(int, int)>& progress,
                                     const std::string& out_source) {
  // --- Everything that can be refused, before any work.
  if (IsInside(out, capture.root))
    throw InputError(out_source, out.string(),
                     "is inside the capture folder " + capture.root.string() +
                         "; write the masks elsewhere (a capture is never written into)");
  image::CheckSegmentationMethod(options.method, "--method");
  const std::string toml = capture.Resolve("capture.toml").string();
  if (capture.realism != "realistic" && capture.realism != "real")
    throw InputError(toml, "key realism",
                     "'" + capture.realism +
                         "': segmentation needs colour images (realistic or real); a clean "
                         "capture's images are its silhouettes already");
  io::ValidateOptions validate;
  validate.cameras = options.cameras;
  validate.require_initial_pose = false;
  io::ValidateCapture(capture, validate);
  if (options.frames == 0 || options.frames < -1)
    throw InputError("--frames", std::to_string(options.frames), "expected at least one frame");
  if (options.sheet_rows < 1) throw InputError("sheet_rows", "", "expected >= 1");
  std::vector<int> cams;
  if (options.cameras.empty()) {
    for (size_t c = 0; c < capture.cameras.size(); ++c) cams.push_back(static_cast<int>(c));
  } else {
    for (const auto& n : options.cameras) cams.push_back(capture.FindCamera(n));
  }
  bool has_truth = true;
  for (int c : cams) {
    const io::CaptureCamera& cam = capture.cameras[c];
    if (cam.background.empty() || cam.background_frames <= 0)
      throw InputError(toml, "camera " + cam.name,
                       "has no background clip (background, background_frames): nothing to "
                       "train the segmentation on");
    has_truth = has_truth && !cam.silhouettes.empty();
  }
  const int count =
      options.frames < 0 ? capture.frame_count : std::min(options.frames, capture.frame_count);

  // --- Train (the same segmenters, options and frame order as ForegroundSource).
  image::SegmenterOptions seg_options = options.segmenter;
  seg_options.fps = capture.fps;
  std::vector<std::unique_ptr<image::Segmenter>> segmenters;
  {
    auto clips = io::OpenFrameSource(capture, io::CaptureStream::kBackground);
    for (int c : cams) {
      const io::CaptureCamera& cam = capture.cameras[c];
      std::vector<cv::Mat> clip;
      for (int f = 0; f < cam.background_frames; ++f) clip.push_back(clips->Read(f, c));
      segmenters.push_back(image::MakeSegmenter(options.method, seg_options, "--method"));
      segmenters.back()->Train(clip, capture.Resolve(cam.background).string());
    }
  }
  auto images = io::OpenFrameSource(capture, io::CaptureStream::kImages);
  std::unique_ptr<io::FrameSource> truths;
  if (has_truth) truths = io::OpenFrameSource(capture, io::CaptureStream::kSilhouettes);

  fs::create_directories(out);
  std::vector<fs::path> mask_dirs;
  for (int c : cams) {
    // Camera names become folder names: keep them file-system safe.
    std::string safe = capture.cameras[c].name;
    for (char& ch : safe)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_')) ch = '_';
    mask_dirs.push_back(out / "masks" / safe);
    fs::create_directories(mask_dirs.back());
  }

  // Sampled frames for the contact sheet: evenly spread, first and last included.
  const int rows = std::min(options.sheet_rows, count);
  std::vector<int> sheet_frames;
  for (int r = 0; r < rows; ++r)
    sheet_frames.push_back(
        capture.first_frame +
        (rows == 1 ? 0 : static_cast<int>(std::lround(r * (count - 1.0) / (rows - 1.0)))));
  std::vector<std::vector<cv::Mat>> sheet(rows);

  std::vector<Accumulator> acc(cams.size());
  std::ostringstream iou_csv;
  iou_csv << "frame,camera,iou\n";
  for (int i = 0; i < count; ++i) {
    const int frame = capture.first_frame + i;
    const auto row_it = std::find(sheet_frames.begin(), sheet_frames.end(), frame);
    for (size_t k = 0; k < cams.size(); ++k) {
      const io::CaptureCamera& cam = capture.cameras[cams[k]];
      const std::string where = cam.name + " frame " + std::to_string(frame);
      const cv::Mat image = images->Read(frame, cams[k]);
      const auto t0 = std::chrono::steady_clock::now();
      const image::Mask mask = segmenters[k]->Segment(image, frame, where);
      acc[k].seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      image::WriteImageAtomically(mask_dirs[k] / io::FormatFramePath("%06d.png", frame),
                                  mask.ToMat());

      Accumulator& a = acc[k];
      ++a.frames;
      const double pixels = static_cast<double>(mask.width()) * mask.height();
      const int64_t fg = mask.Count();
      a.fg_sum += fg / pixels;
      if (fg > 0) {
        const auto comps = image::Components(mask);
        const auto largest = std::max_element(
            comps.begin(), comps.end(),
            [](const image::Component& x, const image::Component& y) { return x.area < y.area; });
        a.largest_sum += static_cast<double>(largest->area) / fg;
        const cv::Rect b = largest->box;
        const int mx = b.width / 10, my = b.height / 10;
        const cv::Rect grown(b.x - mx, b.y - my, b.width + 2 * mx, b.height + 2 * my);
        int64_t inside = 0;
        for (int y = std::max(0, grown.y); y < std::min(mask.height(), grown.br().y); ++y)
          for (const image::Span& s : mask.Row(y))
            inside += std::max(0, std::min(s.x1, grown.br().x) - std::max(s.x0, grown.x));
        a.outside_sum += static_cast<double>(fg - inside) / fg;
        ++a.frames_with_fg;
      }
      std::optional<image::Mask> truth;
      if (has_truth) {
        truth = BinaryImageToMask(truths->Read(frame, cams[k]), where + " (silhouette)");
        const double iou = Iou(mask, *truth);
        a.iou_sum += iou;
        a.iou_min = std::min(a.iou_min, iou);
        iou_csv << frame << "," << cam.name << "," << iou << "\n";
      }
      if (row_it != sheet_frames.end()) {
        char caption[160];
        if (truth)
          std::snprintf(caption, sizeof caption, "%s  frame %d  %s  IoU %.3f", cam.name.c_str(),
                        frame, options.method.c_str(), Iou(mask, *truth));
        else
          std::snprintf(caption, sizeof caption, "%s  frame %d  %s  fg %.1f%%", cam.name.c_str(),
                        frame, options.method.c_str(), 100.0 * fg / pixels);
        sheet[row_it - sheet_frames.begin()].push_back(
            Cell(image, mask, truth ? &*truth : nullptr, caption, options.sheet_cell_width));
      }
    }
    if (progress) progress(i + 1, count);
  }

  // --- Contact sheet, summary, per-frame IoU.
  SegmentCaptureSummary s;
  s.method = options.method;
  s.frames = count;
  s.first_frame = capture.first_frame;
  s.has_truth = has_truth;
  s.out = out;
  s.contact_sheet = out / "contact_sheet.png";
  std::vector<cv::Mat> sheet_rows;
  for (auto& cells : sheet) {
    cv::Mat row;
    cv::hconcat(cells, row);
    sheet_rows.push_back(row);
  }
  cv::Mat contact;
  cv::vconcat(sheet_rows, contact);
  image::WriteImageAtomically(s.contact_sheet, contact);

  nlohmann::json j;
  j["method"] = s.method;
  j["frames"] = s.frames;
  j["first_frame"] = s.first_frame;
  j["has_truth"] = has_truth;
  nlohmann::json per_camera = nlohmann::json::array();
  for (size_t k = 0; k < cams.size(); ++k) {
    const Accumulator& a = acc[k];
    CameraSegmentation c;
    c.name = capture.cameras[cams[k]].name;
    c.foreground_fraction = a.fg_sum / a.frames;
    c.largest_component_share = a.frames_with_fg ? a.largest_sum / a.frames_with_fg : 0.0;
    c.outside_main_box = a.frames_with_fg ? a.outside_sum / a.frames_with_fg : 0.0;
    c.seconds = a.seconds;
    if (has_truth) {
      c.iou_mean = a.iou_sum / a.frames;
      c.iou_min = a.iou_min;
      s.iou_mean += c.iou_mean / cams.size();
    }
    s.cameras.push_back(c);
    nlohmann::json jc;
    jc["name"] = c.name;
    if (has_truth) {
      jc["iou_mean"] = c.iou_mean;
      jc["iou_min"] = c.iou_min;
    }
    jc["foreground_fraction"] = c.foreground_fraction;
    jc["largest_component_share"] = c.largest_component_share;
    jc["outside_main_box"] = c.outside_main_box;
    jc["ms_per_frame"] = 1000.0 * c.seconds / a.frames;
    per_camera.push_back(jc);
  }
  if (has_truth) j["iou_mean"] = s.iou_mean;
  j["cameras"] = per_camera;
  j["masks"] = (out / "masks").string();
  j["contact_sheet"] = s.contact_sheet.string();
  WriteFileAtomically(out / "segment.json", j.dump(1) + "\n");
  if (has_truth) WriteFileAtomically(out / "iou.csv", iou_csv.str());
  return s;
}

}  // namespace umbra::observe
