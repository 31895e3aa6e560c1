#include "umbra/image/segmenter.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "umbra/image/clip_check.h"
#include "umbra/image/components.h"
#include "umbra/image/morphology.h"
#include "umbra/util/error.h"

namespace umbra::image {
namespace {

int SecondsToFrames(double seconds, double fps) {
  return std::max(1, static_cast<int>(std::lround(seconds * fps)));
}

void CheckOptions(const SegmenterOptions& o) {
  auto fail = [](const std::string& key, const std::string& what) {
    throw InputError("segmentation", "option " + key, what);
  };
  if (o.open_radius < 0) fail("open_radius", "expected >= 0");
  if (o.close_radius < 0) fail("close_radius", "expected >= 0");
  if (o.refine_radius < 1) fail("refine_radius", "expected >= 1");
  if (o.refine_passes < 0) fail("refine_passes", "expected >= 0");
  if (!(o.min_area_fraction >= 0 && o.min_area_fraction < 1))
    fail("min_area_fraction", "expected 0 <= fraction < 1");
  if (!(o.fps > 0 && std::isfinite(o.fps))) fail("fps", "expected a frame rate > 0");
  if (!(o.absorb_seconds > 0 && std::isfinite(o.absorb_seconds)))
    fail("absorb_seconds", "expected > 0");
  if (!(o.cache_seconds > 0 && std::isfinite(o.cache_seconds)))
    fail("cache_seconds", "expected > 0");
  if (!(o.mog2_var_threshold > 0)) fail("mog2_var_threshold", "expected > 0");
  if (!(o.knn_dist2_threshold > 0)) fail("knn_dist2_threshold", "expected > 0");
}

// Size, type and order checks shared by the wrappers of OpenCV's models.
class OrderedFrames {
 public:
  void Reset(cv::Size size) {
    size_ = size;
    any_ = false;
  }
  void Check(const cv::Mat& frame, int frame_index, bool stateful, const std::string& method,
             const std::string& source) {
    if (size_.width == 0) throw InputError(source, "", method + " segmenter used before training");
    if (frame.type() != CV_8UC3 || frame.size() != size_)
      throw InputError(source, "frame " + std::to_string(frame_index),
                       "is " + internal::DescribeFrame(frame) + "; expected BGR " +
                           std::to_string(size_.width) + "x" + std::to_string(size_.height) +
                           " CV_8UC3 like the background clip");
    if (stateful && any_ && frame_index <= last_)
      throw InputError(source, "frame " + std::to_string(frame_index),
                       "the " + method + " update needs increasing frame numbers, got " +
                           std::to_string(frame_index) + " after " + std::to_string(last_) +
                           "; train again to start over");
    any_ = true;
    last_ = frame_index;
  }

 private:
  cv::Size size_;
  bool any_ = false;
  int last_ = 0;
};

// A mask of the pixels of an OpenCV foreground image that are foreground (255; shadows are 127).
Mask ForegroundOf(const cv::Mat& labels, const std::string& source) {
  cv::Mat binary;
  cv::threshold(labels, binary, 200, 255, cv::THRESH_BINARY);
  return Mask::FromMat(binary, source);
}

// The common finish of every method: RefineBoundary, refine_passes times.
Mask Refine(Mask mask, const cv::Mat& frame, const cv::Mat& background, double gain,
            const SegmenterOptions& o) {
  for (int pass = 0; pass < o.refine_passes; ++pass)
    mask = RefineBoundary(mask, frame, background, gain, o.refine_radius);
  return mask;
}

class CodebookSegmenter final : public Segmenter {
 public:
  explicit CodebookSegmenter(const SegmenterOptions& o) : options_(o) {
    CodebookModel::Options c = o.codebook;
    c.layered = o.update && c.layered;
    c.adapt = o.update && c.adapt;
    c.absorb_frames = SecondsToFrames(o.absorb_seconds, o.fps);
    c.delete_frames = c.absorb_frames;
    c.cache_frames = SecondsToFrames(o.cache_seconds, o.fps);
    model_ = CodebookModel(c);
  }
  std::string_view name() const override { return "codebook"; }
  void Train(const std::vector<cv::Mat>& frames, const std::string& source) override {
    model_.Train(frames, source);
  }
  Mask Segment(const cv::Mat& frame, int frame_index, const std::string& source) override {
    CodebookModel::Stats stats;
    const Mask clean =
        CleanForeground(model_.Segment(frame, frame_index, &stats, source), options_);
    return Refine(clean, frame, model_.background(), stats.gain, options_);
  }
  bool stateful() const override { return model_.options().layered || model_.options().adapt; }

 private:
  SegmenterOptions options_;
  CodebookModel model_;
};

class MedianSegmenter final : public Segmenter {
 public:
  explicit MedianSegmenter(const SegmenterOptions& o) : options_(o) {
    BackgroundModel::Options m = o.median;
    m.open_radius = 0;  // the common clean-up instead
    m.close_radius = 0;
    m.min_area_fraction = 0;
    model_ = BackgroundModel(m);
  }
  std::string_view name() const override { return "median"; }
  void Train(const std::vector<cv::Mat>& frames, const std::string& source) override {
    model_.Train(frames, source);
  }
  Mask Segment(const cv::Mat& frame, int frame_index, const std::string& source) override {
    BackgroundModel::SegmentStats stats;
    const Mask clean = CleanForeground(model_.Segment(frame, &stats, source), options_);
    return Refine(clean, frame, model_.median(), stats.gain, options_);
  }
  bool stateful() const override { return false; }

 private:
  SegmenterOptions options_;
  BackgroundModel model_;
};

// MOG2 and KNN. Training: the clip with OpenCV's automatic rate (1 / min(2 n, history) for the
// n-th frame), `passes` times over. Segmenting: 1 / (absorb_seconds * fps), or 0 (MOG2) / the
// smallest rate KNN's update periods allow (KNN) without `update`.
class OpenCvSegmenter final : public Segmenter {
 public:
  OpenCvSegmenter(std::string method, const SegmenterOptions& o)
      : method_(std::move(method)), options_(o) {
    segment_rate_ = o.update ? 1.0 / (o.absorb_seconds * o.fps) : 0.0;
  }
  std::string_view name() const override { return method_; }
  void Train(const std::vector<cv::Mat>& frames, const std::string& source) override {
    internal::CheckEmptySceneClip(frames, source);
    const int history = std::max(500, static_cast<int>(frames.size()));
    int passes = 1;
    if (method_ == "mog2") {
      auto m = cv::createBackgroundSubtractorMOG2(history, options_.mog2_var_threshold, true);
      m->setShadowThreshold(options_.codebook.alpha);
      model_ = m;
    } else {
      auto k = cv::createBackgroundSubtractorKNN(history, options_.knn_dist2_threshold, true);
      k->setShadowThreshold(options_.codebook.alpha);
      model_ = k;
      passes = 2;  // KNN fills its short, mid and long term sample sets one sample at a time
    }
    cv::Mat labels;
    int fed = 0;
    for (int pass = 0; pass < passes; ++pass)
      for (const cv::Mat& f : frames) {
        SeedRandom(--fed);
        model_->apply(f, labels, -1);
      }
    frames_.Reset(frames[0].size());
    cv::Mat background;
    model_->getBackgroundImage(background);
    background.convertTo(background_, CV_32FC3);
  }
  Mask Segment(const cv::Mat& frame, int frame_index, const std::string& source) override {
    frames_.Check(frame, frame_index, stateful(), method_, source);
    cv::Mat labels;
    double rate = segment_rate_;
    // KNN turns the rate into sample-update periods through log(1 - rate): 0 is undefined.
    if (method_ == "knn" && rate <= 0) rate = 1e-7;
    SeedRandom(frame_index);
    model_->apply(frame, labels, rate);
    const Mask clean = CleanForeground(ForegroundOf(labels, source), options_);
    return Refine(clean, frame, background_, 1.0, options_);
  }
  bool stateful() const override { return options_.update; }

 private:
  // KNN draws its update schedule from OpenCV's per-thread generator: seed it from the frame
  // number so that the same frames give the same masks on any thread.
  static void SeedRandom(int frame_index) {
    cv::theRNG().state = 0x5E6D0000ULL ^ static_cast<uint64_t>(static_cast<uint32_t>(frame_index));
  }

  std::string method_;
  SegmenterOptions options_;
  double segment_rate_ = 0;
  cv::Ptr<cv::BackgroundSubtractor> model_;
  cv::Mat background_;  // the empty scene after training (CV_32FC3), for RefineBoundary
  OrderedFrames frames_;
};

}  // namespace

void CheckSegmentationMethod(std::string_view method, const std::string& source) {
  if (method == "codebook" || method == "median" || method == "mog2" || method == "knn") return;
  throw InputError(source, "",
                   "unknown segmentation method '" + std::string(method) + "'; expected one of " +
                       kSegmentationMethods);
}

std::unique_ptr<Segmenter> MakeSegmenter(std::string_view method, const SegmenterOptions& options,
                                         const std::string& method_source) {
  CheckSegmentationMethod(method, method_source);
  CheckOptions(options);
  if (method == "codebook") return std::make_unique<CodebookSegmenter>(options);
  if (method == "median") return std::make_unique<MedianSegmenter>(options);
  return std::make_unique<OpenCvSegmenter>(std::string(method), options);
}

Mask RefineBoundary(const Mask& mask, const cv::Mat& frame, const cv::Mat& background, double gain,
                    int window_radius) {
  if (mask.None() || window_radius < 1) return mask;
  const Mask inner = Erode(mask, 1);
  const Mask band = Diff(Dilate(mask, 1), inner);
  const cv::Mat inner8 = inner.ToMat(1);
  cv::Mat out = mask.ToMat();
  const int w = frame.cols, h = frame.rows, r = window_radius;
  const float g = static_cast<float>(gain);
  for (int y = 0; y < h; ++y) {
    const uint8_t* px = frame.ptr<uint8_t>(y);
    const cv::Vec3f* bg = background.ptr<cv::Vec3f>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    for (const Span& run : band.Row(y)) {
      for (int x = run.x0; x < run.x1; ++x) {
        // The mean colour of the sure foreground nearby.
        int n = 0, sum[3] = {0, 0, 0};
        for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy) {
          const uint8_t* in = inner8.ptr<uint8_t>(yy);
          const uint8_t* q = frame.ptr<uint8_t>(yy);
          for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx) {
            if (!in[xx]) continue;
            ++n;
            for (int c = 0; c < 3; ++c) sum[c] += q[3 * xx + c];
          }
        }
        if (n == 0) continue;
        float d_fg = 0, d_bg = 0;
        for (int c = 0; c < 3; ++c) {
          const float v = px[3 * x + c];
          const float f = static_cast<float>(sum[c]) / n - v;
          const float b = g * bg[x][c] - v;
          d_fg += f * f;
          d_bg += b * b;
        }
        o[x] = d_fg < d_bg ? 255 : 0;
      }
    }
  }
  return Mask::FromMat(out);
}

Mask CleanForeground(const Mask& raw, const SegmenterOptions& options) {
  Mask mask = raw;
  if (options.open_radius > 0) mask = Open(mask, options.open_radius);
  if (options.close_radius > 0) mask = Close(mask, options.close_radius);
  const auto min_area = static_cast<int64_t>(
      std::lround(options.min_area_fraction * static_cast<double>(mask.width()) * mask.height()));
  if (min_area > 1) mask = RemoveSmallComponents(mask, min_area);
  return mask;
}

}  // namespace umbra::image
