#include "umbra/export/overlay.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "umbra/body/skeleton.h"
#include "umbra/image/image_file.h"
#include "umbra/observe/foreground.h"
#include "umbra/util/error.h"

namespace umbra::exporting {
namespace {

namespace fs = std::filesystem;

// Line widths and font sizes grow with the image: one unit per 288 rows (the thesis's
// 384x288 cameras draw one-pixel outlines).
int Unit(int height) { return std::max(1, static_cast<int>(std::lround(height / 288.0))); }

cv::Point ToPixel(const cv::Point2d& p) {
  // cv drawing with 4 fractional bits keeps sub-pixel positions of the projections.
  return {static_cast<int>(std::lround(p.x * 16)), static_cast<int>(std::lround(p.y * 16))};
}
constexpr int kShift = 4;

void OutlinedText(cv::Mat& canvas, const std::string& text, cv::Point at, double scale,
                  const cv::Scalar& colour) {
  const int thick = std::max(1, static_cast<int>(std::lround(scale * 1.6)));
  cv::putText(canvas, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), thick + 2,
              cv::LINE_AA);
  cv::putText(canvas, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thick, cv::LINE_AA);
}

std::vector<std::vector<cv::Point>> Contours(const image::Mask& mask) {
  std::vector<std::vector<cv::Point>> contours;
  if (mask.None()) return contours;
  cv::Mat m = mask.ToMat();
  cv::findContours(m, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  return contours;
}

// The message of an InputError without its "source, where: " prefix.
std::string WhatOf(const InputError& e) {
  std::string prefix = e.source();
  if (!e.where().empty()) prefix += ", " + e.where();
  prefix += ": ";
  const std::string what = e.what();
  return what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
}

}  // namespace

int PartSide(int part) {
  switch (part) {
    case body::kOSL:
    case body::kUSL:
    case body::kFUL:
    case body::kFBL:
    case body::kSBL:
    case body::kOAL:
    case body::kUAL:
    case body::kHAL:
    case body::kFIL:
      return 1;
    case body::kOSR:
    case body::kUSR:
    case body::kFUR:
    case body::kFBR:
    case body::kSBR:
    case body::kOAR:
    case body::kUAR:
    case body::kHAR:
    case body::kFIR:
      return -1;
    default:
      return 0;
  }
}

OverlayPainter::OverlayPainter(const body::BodyModel& model, const body::ParameterSet& set,
                               const camera::Rig& rig, OverlayStyle style)
    : model_(&model),
      set_(&set),
      rig_(&rig),
      style_(style),
      renderer_(model.surface(), 0.0f),
      state_(model) {}

void OverlayPainter::Pose(const Eigen::VectorXd& pose) {
  if (pose.size() != set_->size())
    throw InputError("pose", "",
                     "has " + std::to_string(pose.size()) + " values, the parameter set '" +
                         std::string(set_->name()) + "' " + std::to_string(set_->size()));
  state_.Update(set_->ToAngles(pose));
}

image::Mask OverlayPainter::ModelMask(const Eigen::VectorXd& pose, int c) {
  Pose(pose);
  image::RowSpans spans;
  renderer_.Render((*rig_)[c], state_.WorldVertices(), body::PartMask().set(), scratch_, &spans);
  return image::Mask::FromSpans(spans);
}

std::vector<std::vector<cv::Point>> OverlayPainter::ModelOutline(const Eigen::VectorXd& pose,
                                                                 int c) {
  return Contours(ModelMask(pose, c));
}

std::vector<std::optional<cv::Point2d>> OverlayPainter::ProjectedJointPoints(
    const Eigen::VectorXd& pose, int c) {
  Pose(pose);
  const camera::Camera& camera = (*rig_)[c];
  std::vector<std::optional<cv::Point2d>> out;
  for (const Eigen::Vector3d& p : state_.JointPoints()) {
    if (!camera.Projectable(p)) {
      out.emplace_back();
      continue;
    }
    const Eigen::Vector2d uv = camera.Project(p);
    out.emplace_back(cv::Point2d(uv.x(), uv.y()));
  }
  return out;
}

cv::Mat OverlayPainter::Draw(const cv::Mat& image, int c, const Eigen::VectorXd& pose,
                             const image::Mask* foreground, const std::string& label,
                             const std::string& source) {
  const camera::Camera& camera = (*rig_)[c];
  if (image.cols != camera.width() || image.rows != camera.height())
    throw InputError(source, "",
                     "the image is " + std::to_string(image.cols) + "x" +
                         std::to_string(image.rows) + ", but the calibration of camera '" +
                         camera.name() + "' is for " + std::to_string(camera.width()) + "x" +
                         std::to_string(camera.height()));
  if (foreground &&
      (foreground->width() != camera.width() || foreground->height() != camera.height()))
    throw InputError(source, "",
                     "the foreground mask is " + std::to_string(foreground->width()) + "x" +
                         std::to_string(foreground->height()) + ", camera '" + camera.name() +
                         "' " + std::to_string(camera.width()) + "x" +
                         std::to_string(camera.height()));
  cv::Mat canvas;
  cv::Mat eight = image;
  if (image.depth() != CV_8U) image.convertTo(eight, CV_8U);
  if (eight.channels() == 1) {
    cv::cvtColor(eight * 0.5, canvas, cv::COLOR_GRAY2BGR);  // binary: half brightness
  } else if (eight.channels() == 4) {
    cv::cvtColor(eight, canvas, cv::COLOR_BGRA2BGR);
  } else if (eight.channels() == 3) {
    canvas = eight.clone();
  } else {
    throw InputError(
        source, "",
        "expected a grey or colour image, got " + std::to_string(eight.channels()) + " channels");
  }

  const int unit = Unit(canvas.rows);
  if (foreground)
    cv::drawContours(canvas, Contours(*foreground), -1, style_.foreground_outline, unit,
                     cv::LINE_8);
  cv::drawContours(canvas, ModelOutline(pose, c), -1, style_.model_outline, unit, cv::LINE_8);

  // The inner model: bones along the kinematic tree (Table 3.1), to the end points that extend
  // a chain (skull top, toe and finger tips), the line of sight, joints and eyes as dots.
  const auto joints = ProjectedJointPoints(pose, c);
  auto colour_of = [&](int side) {
    return side > 0 ? style_.left : side < 0 ? style_.right : style_.centre;
  };
  auto bone = [&](int a, int b, int side, int thickness) {
    if (!joints[a] || !joints[b]) return;
    cv::line(canvas, ToPixel(*joints[a]), ToPixel(*joints[b]), colour_of(side), thickness,
             cv::LINE_AA, kShift);
  };
  auto dot = [&](int a, int side, int radius) {
    if (!joints[a]) return;
    cv::circle(canvas, ToPixel(*joints[a]), (radius + 1) << kShift, cv::Scalar(0, 0, 0), cv::FILLED,
               cv::LINE_AA, kShift);
    cv::circle(canvas, ToPixel(*joints[a]), radius << kShift, colour_of(side), cv::FILLED,
               cv::LINE_AA, kShift);
  };
  const int end = body::kNumParts;  // joint point index of end point 0
  // Centre first, so the limbs of either side stay visible where they cross the torso.
  for (int side : {0, 1, -1}) {
    for (int p = 1; p < body::kNumParts; ++p)
      if (PartSide(p) == side) bone(body::Part(p).parent, p, side, unit + 1);
    for (int e : {body::kKO0, body::kFBL0, body::kFBR0, body::kFIL0, body::kFIR0}) {
      const int parent = body::EndPoints()[e].parent;
      if (PartSide(parent) == side) bone(parent, end + e, side, unit + 1);
    }
  }
  // The line of sight (SEH to SEH0, l19 = 500 mm) shortened to 150 mm: a nose that shows where
  // the head faces without crossing the picture.
  {
    const auto points = state_.JointPoints();
    const Eigen::Vector3d eye = points[body::kSEH];
    const Eigen::Vector3d gaze = eye + 150.0 * (points[end + body::kSEH0] - eye).normalized();
    if (joints[body::kSEH] && camera.Projectable(gaze)) {
      const Eigen::Vector2d uv = camera.Project(gaze);
      cv::line(canvas, ToPixel(*joints[body::kSEH]), ToPixel({uv.x(), uv.y()}), style_.centre, unit,
               cv::LINE_AA, kShift);
    }
  }
  for (int p = 0; p < body::kNumParts; ++p) dot(p, PartSide(p), unit + 1);
  for (int e : {body::kKO0, body::kFBL0, body::kFBR0, body::kFIL0, body::kFIR0})
    dot(end + e, PartSide(body::EndPoints()[e].parent), unit);
  dot(end + body::kKO00, 1, unit);    // left eye
  dot(end + body::kKO000, -1, unit);  // right eye

  const double font = 0.4 * unit;
  const int line = static_cast<int>(std::lround(16 * unit));
  if (!label.empty()) OutlinedText(canvas, label, {4 * unit, line}, font, {255, 255, 255});
  if (style_.legend) {
    std::vector<std::pair<std::string, cv::Scalar>> keys = {{"model", style_.model_outline}};
    if (foreground) keys.emplace_back("foreground", style_.foreground_outline);
    keys.emplace_back("left", style_.left);
    keys.emplace_back("right", style_.right);
    int y = canvas.rows - 4 * unit - line * static_cast<int>(keys.size() - 1);
    for (const auto& [text, colour] : keys) {
      OutlinedText(canvas, text, {4 * unit, y}, font, colour);
      y += line;
    }
  }
  return canvas;
}

OverlayWriter::OverlayWriter(const io::Capture& capture, std::vector<int> camera_index,
                             const body::Shape& shape, const body::ParameterSet& set, fs::path out,
                             OverlayStyle style)
    : capture_(&capture),
      camera_index_(std::move(camera_index)),
      out_(std::move(out)),
      model_(shape) {
  for (int c : camera_index_) {
    UMBRA_CHECK(c >= 0 && c < static_cast<int>(capture.cameras.size()), "camera index");
    rig_.Add(capture.rig[c]);
  }
  painter_ = std::make_unique<OverlayPainter>(model_, set, rig_, style);
  images_ = io::OpenFrameSource(capture, io::CaptureStream::kImages);
  for (int c : camera_index_) fs::create_directories(out_ / capture.cameras[c].name);
}

OverlayWriter::~OverlayWriter() = default;

fs::path OverlayWriter::FramePath(const std::string& camera, int frame) const {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.png", frame);
  return out_ / camera / name;
}

void OverlayWriter::WriteFrame(int frame, const Eigen::VectorXd& pose,
                               const std::vector<image::Mask>* foreground) {
  const int first = capture_->first_frame, last = first + capture_->frame_count - 1;
  if (frame < first || frame > last)
    throw InputError(
        "frame " + std::to_string(frame), "",
        "is outside the capture's frames " + std::to_string(first) + ".." + std::to_string(last));
  UMBRA_CHECK(!foreground || foreground->size() == camera_index_.size(), "mask count");
  for (size_t i = 0; i < camera_index_.size(); ++i) {
    const io::CaptureCamera& cam = capture_->cameras[camera_index_[i]];
    const cv::Mat image = images_->Read(frame, camera_index_[i]);
    const std::string file =
        io::IsFramePattern(cam.images)
            ? capture_->Resolve(io::FormatFramePath(cam.images, frame)).string()
            : capture_->Resolve(cam.images).string();
    const cv::Mat drawn = painter_->Draw(
        image, static_cast<int>(i), pose, foreground ? &(*foreground)[i] : nullptr,
        cam.name + "  frame " + std::to_string(frame), file + ", frame " + std::to_string(frame));
    image::WriteImageAtomically(FramePath(cam.name, frame), drawn);
  }
}

OverlayFiles OverlayWriter::Finish(const std::vector<int>& frames, double fps, int sheet_rows,
                                   bool video) {
  OverlayFiles files;
  for (int c : camera_index_) files.cameras.push_back(capture_->cameras[c].name);
  // The frames drawn for every camera.
  std::vector<int> present;
  for (int f : frames) {
    bool all = true;
    for (const auto& name : files.cameras) all = all && fs::exists(FramePath(name, f));
    if (all) present.push_back(f);
  }
  files.frames = static_cast<int>(present.size());
  if (present.size() < frames.size())
    files.warnings.push_back(std::to_string(frames.size() - present.size()) + " of " +
                             std::to_string(frames.size()) +
                             " frames have no overlay image (not drawn in an earlier run?)");
  if (present.empty()) return files;

  if (video) {
    for (const auto& name : files.cameras) {
      const cv::Mat first = cv::imread(FramePath(name, present.front()).string());
      cv::VideoWriter writer;
      std::string codec = "mp4v";
      fs::path path = out_ / (name + ".mp4");
      fs::path part = out_ / (name + ".part.mp4");
      writer.open(part.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, first.size());
      if (!writer.isOpened()) {
        codec = "MJPG";
        path = out_ / (name + ".avi");
        part = out_ / (name + ".part.avi");
        writer.open(part.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, first.size());
      }
      if (!writer.isOpened()) {
        files.warnings.push_back("this OpenCV build writes neither mp4v nor MJPG video; no " +
                                 name + " video");
        continue;
      }
      if (codec != "mp4v" && files.video_codec.empty())
        files.warnings.push_back(
            "this OpenCV build cannot write MPEG-4 (mp4v): wrote Motion JPEG .avi instead");
      files.video_codec = codec;
      for (int f : present) {
        const fs::path png = FramePath(name, f);
        cv::Mat image = cv::imread(png.string());
        if (image.empty()) throw InputError(png.string(), "", "cannot read the overlay image");
        if (image.size() != first.size()) cv::resize(image, image, first.size());
        writer.write(image);
      }
      writer.release();
      fs::rename(part, path);
      files.videos.push_back(path);
    }
  }

  // Contact sheet: up to sheet_rows frames, evenly spaced, one column per camera; tiles at most
  // 400 pixels wide.
  const int rows = std::max(1, std::min<int>(sheet_rows, static_cast<int>(present.size())));
  std::vector<cv::Mat> sheet_rows_images;
  for (int r = 0; r < rows; ++r) {
    const size_t index = rows == 1 ? 0 : static_cast<size_t>(r) * (present.size() - 1) / (rows - 1);
    std::vector<cv::Mat> tiles;
    int tile_rows = 0;  // of the first tile, before its frame
    for (const auto& name : files.cameras) {
      cv::Mat tile = cv::imread(FramePath(name, present[index]).string());
      if (tile.empty())
        throw InputError(FramePath(name, present[index]).string(), "",
                         "cannot read the overlay image");
      if (tile.cols > 400)
        cv::resize(tile, tile, {400, static_cast<int>(std::lround(tile.rows * 400.0 / tile.cols))},
                   0, 0, cv::INTER_AREA);
      if (tiles.empty()) tile_rows = tile.rows;
      if (tile.rows != tile_rows)  // cameras of different sizes: the first one's height
        cv::resize(
            tile, tile,
            {static_cast<int>(std::lround(tile.cols * double(tile_rows) / tile.rows)), tile_rows},
            0, 0, cv::INTER_AREA);
      cv::copyMakeBorder(tile, tile, 2, 2, 2, 2, cv::BORDER_CONSTANT, cv::Scalar(40, 40, 40));
      tiles.push_back(tile);
    }
    cv::Mat row;
    cv::hconcat(tiles, row);
    if (!sheet_rows_images.empty() && row.cols != sheet_rows_images.front().cols)
      cv::resize(row, row, {sheet_rows_images.front().cols, row.rows});
    sheet_rows_images.push_back(row);
  }
  cv::Mat sheet;
  cv::vconcat(sheet_rows_images, sheet);
  files.contact_sheet = out_ / "contact_sheet.png";
  image::WriteImageAtomically(files.contact_sheet, sheet);
  return files;
}

OverlayFiles WriteOverlays(const io::Capture& capture, const io::Motion& motion,
                           const fs::path& out, const OverlayOptions& options,
                           const std::function<void(int, int)>& progress) {
  std::vector<std::string> names = options.cameras;
  if (names.empty())
    for (const auto& c : capture.cameras) names.push_back(c.name);
  capture.rig.Subset(names, "--cameras");  // refuses unknown and repeated names
  std::vector<int> camera_index;
  for (const auto& n : names) camera_index.push_back(capture.FindCamera(n));
  if (options.every < 1)
    throw InputError("--every", "",
                     "expected a whole number >= 1, got " + std::to_string(options.every));

  std::vector<int> requested = options.frames;
  const std::string source = options.frames.empty() ? "motion" : "--frames";
  if (requested.empty())
    for (int f = 0; f < motion.num_frames(); ++f) requested.push_back(motion.first_frame + f);
  if (requested.empty()) throw InputError("motion", "", "holds no frame to draw");
  const int capture_last = capture.first_frame + capture.frame_count - 1;
  const int motion_last = motion.first_frame + motion.num_frames() - 1;
  std::vector<int> frames;
  for (size_t i = 0; i < requested.size(); ++i) {
    const int f = requested[i];
    if (f < capture.first_frame || f > capture_last)
      throw InputError(source, "frame " + std::to_string(f),
                       "is outside the capture's frames " + std::to_string(capture.first_frame) +
                           ".." + std::to_string(capture_last));
    if (f < motion.first_frame || f > motion_last)
      throw InputError(source, "frame " + std::to_string(f),
                       "is not in the motion, which holds frames " +
                           std::to_string(motion.first_frame) + ".." + std::to_string(motion_last));
    if (i % options.every == 0) frames.push_back(f);
  }

  std::unique_ptr<observe::ForegroundSource> foreground;
  if (options.foreground) {
    try {
      foreground = std::make_unique<observe::ForegroundSource>(capture, camera_index);
    } catch (const InputError& e) {
      throw InputError(e.source(), e.where(),
                       WhatOf(e) +
                           "; to draw without the foreground outline, add "
                           "--no-foreground");
    }
  }
  OverlayWriter writer(capture, camera_index, motion.shape, *motion.set, out);
  for (size_t i = 0; i < frames.size(); ++i) {
    const int f = frames[i];
    std::vector<image::Mask> masks;
    if (foreground) masks = foreground->Read(f);
    writer.WriteFrame(f, motion.poses[f - motion.first_frame], foreground ? &masks : nullptr);
    if (progress) progress(static_cast<int>(i) + 1, static_cast<int>(frames.size()));
  }
  return writer.Finish(frames, motion.fps / options.every, options.sheet_rows, options.video);
}

nlohmann::json ToJson(const OverlayFiles& files) {
  std::vector<std::string> videos;
  for (const auto& v : files.videos) videos.push_back(v.string());
  return {{"cameras", files.cameras},
          {"frames", files.frames},
          {"videos", videos},
          {"video_codec", files.video_codec},
          {"contact_sheet", files.contact_sheet.string()},
          {"warnings", files.warnings}};
}

std::vector<int> ParseFrameList(const std::string& text, const std::string& option) {
  std::vector<int> frames;
  auto parse = [&](const std::string& s) {
    int v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || ptr != s.data() + s.size() || v < 0)
      throw InputError(
          option, "",
          "'" + text + "': expected frame numbers and ranges such as 0-9,15 (got '" + s + "')");
    return v;
  };
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const size_t dash = item.find('-');
    if (dash == std::string::npos) {
      frames.push_back(parse(item));
    } else {
      const int a = parse(item.substr(0, dash)), b = parse(item.substr(dash + 1));
      if (b < a) throw InputError(option, "", "'" + item + "': a range must not run backwards");
      if (b - a >= 10'000'000)
        throw InputError(option, "", "'" + item + "': more than 10 million frames");
      for (int f = a; f <= b; ++f) frames.push_back(f);
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return frames;
}

}  // namespace umbra::exporting
