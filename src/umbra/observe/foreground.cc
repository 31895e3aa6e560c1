#include "umbra/observe/foreground.h"

#include <opencv2/imgproc.hpp>

#include "umbra/util/error.h"

namespace umbra::observe {

image::Mask BinaryImageToMask(const cv::Mat& image, const std::string& source) {
  cv::Mat gray = image;
  if (image.channels() == 3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  if (image.channels() == 4) cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  if (gray.depth() != CV_8U) gray.convertTo(gray, CV_8U);
  cv::Mat binary;
  cv::threshold(gray, binary, 127, 255, cv::THRESH_BINARY);
  return image::Mask::FromMat(binary, source);
}

ForegroundSource::ForegroundSource(const io::Capture& capture, std::vector<int> camera_index,
                                   const std::string& method,
                                   const image::SegmenterOptions& options,
                                   const std::string& method_source)
    : capture_(&capture),
      camera_index_(std::move(camera_index)),
      method_(method),
      options_(options) {
  image::CheckSegmentationMethod(method_, method_source);
  options_.fps = capture.fps;
  io::CaptureStream stream;
  if (capture.realism == "clean") {
    stream = io::CaptureStream::kImages;  // the camera images are the silhouettes
  } else if (capture.realism == "real" && !capture.cameras.empty() &&
             !capture.cameras[0].silhouettes.empty()) {
    stream = io::CaptureStream::kSilhouettes;  // a real recording segmented elsewhere
  } else if (capture.realism == "realistic" || capture.realism == "real") {
    stream = io::CaptureStream::kImages;  // colour images: background segmentation
    segment_ = true;
  } else {
    throw InputError(capture.Resolve("capture.toml").string(), "key realism",
                     "'" + capture.realism + "' is unknown; expected clean, realistic or real");
  }
  if (segment_) {
    for (int c : camera_index_) {
      const io::CaptureCamera& cam = capture.cameras[c];
      if (cam.background.empty() || cam.background_frames <= 0)
        throw InputError(capture.Resolve("capture.toml").string(), "camera " + cam.name,
                         "'" + capture.realism +
                             "' colour capture without a background clip: expected background "
                             "and background_frames (the empty scene) or silhouettes");
    }
    Train();
  }
  source_ = io::OpenFrameSource(capture, stream);
}

void ForegroundSource::Train() {
  const io::Capture& capture = *capture_;
  segmenters_.clear();
  auto clips = io::OpenFrameSource(capture, io::CaptureStream::kBackground);
  for (int c : camera_index_) {
    const io::CaptureCamera& cam = capture.cameras[c];
    std::vector<cv::Mat> clip;
    for (int f = 0; f < cam.background_frames; ++f) clip.push_back(clips->Read(f, c));
    auto segmenter = image::MakeSegmenter(method_, options_);
    segmenter->Train(clip, capture.Resolve(cam.background).string());
    stateful_ = segmenter->stateful();
    segmenters_.push_back(std::move(segmenter));
  }
  next_frame_ = capture.first_frame;
}

std::vector<image::Mask> ForegroundSource::SegmentFrame(int frame) {
  std::vector<image::Mask> masks;
  for (size_t c = 0; c < camera_index_.size(); ++c) {
    const std::string where =
        capture_->cameras[camera_index_[c]].name + " frame " + std::to_string(frame);
    masks.push_back(segmenters_[c]->Segment(source_->Read(frame, camera_index_[c]), frame, where));
  }
  return masks;
}

std::vector<image::Mask> ForegroundSource::Read(int frame) {
  if (!segment_) {
    std::vector<image::Mask> masks;
    for (int c : camera_index_) {
      const std::string where = capture_->cameras[c].name + " frame " + std::to_string(frame);
      masks.push_back(BinaryImageToMask(source_->Read(frame, c), where));
    }
    return masks;
  }
  if (!stateful_) return SegmentFrame(frame);
  // The mask of `frame` is the one after segmenting first_frame..frame in order.
  if (frame < next_frame_) Train();
  while (next_frame_ < frame) SegmentFrame(next_frame_++);
  next_frame_ = frame + 1;
  return SegmentFrame(frame);
}

}  // namespace umbra::observe
