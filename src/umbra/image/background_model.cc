#include "umbra/image/background_model.h"

#include <algorithm>
#include <cmath>

#include "umbra/image/clip_check.h"
#include "umbra/image/components.h"
#include "umbra/image/morphology.h"
#include "umbra/util/error.h"

namespace umbra::image {
namespace {

constexpr double kMadToSigma = 1.4826;
constexpr float kMinGainSum = 30.0f;  // darker median pixels carry no usable gain ratio

// Median of v (reorders v); the mean of the two middle values for an even count.
float Median(std::vector<float>& v) {
  const size_t n = v.size(), h = n / 2;
  std::nth_element(v.begin(), v.begin() + h, v.end());
  if (n % 2 == 1) return v[h];
  const float lower = *std::max_element(v.begin(), v.begin() + h);
  return 0.5f * (lower + v[h]);
}

}  // namespace

void BackgroundModel::Train(const std::vector<cv::Mat>& frames, const std::string& source) {
  internal::CheckEmptySceneClip(frames, source);
  const cv::Mat& first = frames[0];
  const int w = first.cols, h = first.rows, n = static_cast<int>(frames.size());
  median_.create(h, w, CV_32FC3);
  spread_.create(h, w, CV_32FC3);
  median_sum_.create(h, w, CV_32FC1);
  std::vector<float> values(n), deviations(n);
  const float floor = static_cast<float>(options_.min_spread);
  for (int y = 0; y < h; ++y) {
    cv::Vec3f* med = median_.ptr<cv::Vec3f>(y);
    cv::Vec3f* spr = spread_.ptr<cv::Vec3f>(y);
    float* sum = median_sum_.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        for (int i = 0; i < n; ++i) values[i] = frames[i].ptr<uint8_t>(y)[3 * x + c];
        const float m = Median(values);
        for (int i = 0; i < n; ++i) deviations[i] = std::abs(values[i] - m);
        med[x][c] = m;
        spr[x][c] = std::max(floor, static_cast<float>(kMadToSigma * Median(deviations)));
      }
      sum[x] = med[x][0] + med[x][1] + med[x][2];
    }
  }
}

cv::Mat BackgroundModel::Classify(const cv::Mat& frame, double gain, int64_t* shadow,
                                  int64_t* foreground) const {
  cv::Mat out(frame.size(), CV_8UC1);
  const float inv_gain = static_cast<float>(1.0 / gain);
  const float t = static_cast<float>(options_.threshold);
  const float ts = static_cast<float>(options_.shadow_threshold);
  const float lo = static_cast<float>(options_.shadow_min_ratio);
  const float hi = static_cast<float>(options_.shadow_max_ratio);
  int64_t n_shadow = 0, n_fg = 0;
  for (int y = 0; y < frame.rows; ++y) {
    const uint8_t* p = frame.ptr<uint8_t>(y);
    const cv::Vec3f* med = median_.ptr<cv::Vec3f>(y);
    const cv::Vec3f* spr = spread_.ptr<cv::Vec3f>(y);
    const float* msum = median_sum_.ptr<float>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < frame.cols; ++x) {
      float v[3], d = 0.0f;
      for (int c = 0; c < 3; ++c) {
        v[c] = p[3 * x + c] * inv_gain;
        d = std::max(d, std::abs(v[c] - med[x][c]) / spr[x][c]);
      }
      uint8_t label = 0;
      if (d > t) {
        label = 255;
        // Cast shadow: darker by a ratio in [lo, hi], otherwise the same colour.
        const float ratio = msum[x] > 0.0f ? (v[0] + v[1] + v[2]) / msum[x] : 0.0f;
        if (ratio >= lo && ratio <= hi) {
          float ds = 0.0f;
          for (int c = 0; c < 3; ++c)
            ds = std::max(ds, std::abs(v[c] - ratio * med[x][c]) / spr[x][c]);
          if (ds <= ts) {
            label = 0;
            ++n_shadow;
          }
        }
      }
      n_fg += label != 0;
      o[x] = label;
    }
  }
  if (shadow) *shadow = n_shadow;
  if (foreground) *foreground = n_fg;
  return out;
}

Mask BackgroundModel::Segment(const cv::Mat& frame, SegmentStats* stats,
                              const std::string& source) const {
  if (!trained()) throw InputError(source, "", "background model used before training");
  if (frame.type() != CV_8UC3 || frame.size() != median_.size())
    throw InputError(source, "",
                     "frame is " + internal::DescribeFrame(frame) + "; expected BGR " +
                         std::to_string(median_.cols) + "x" + std::to_string(median_.rows) +
                         " CV_8UC3 like the background clip");
  // Gain: median brightness ratio over all usable pixels, then over those found background.
  double gain = 1.0;
  std::vector<float> ratios;
  ratios.reserve(frame.total());
  auto ratio_median = [&](const cv::Mat* classes) {
    ratios.clear();
    for (int y = 0; y < frame.rows; ++y) {
      const uint8_t* p = frame.ptr<uint8_t>(y);
      const float* msum = median_sum_.ptr<float>(y);
      const uint8_t* k = classes ? classes->ptr<uint8_t>(y) : nullptr;
      for (int x = 0; x < frame.cols; ++x)
        if (msum[x] >= kMinGainSum && (!k || k[x] == 0))
          ratios.push_back((p[3 * x] + p[3 * x + 1] + p[3 * x + 2]) / msum[x]);
    }
    return ratios.empty() ? gain : static_cast<double>(Median(ratios));
  };
  if (options_.compensate_gain) {
    gain = ratio_median(nullptr);
    // Background pixels of a first pass, without shadow: foreground and shadow marked.
    cv::Mat first(frame.size(), CV_8UC1);
    const float inv_gain = static_cast<float>(1.0 / gain);
    const float t = static_cast<float>(options_.threshold);
    for (int y = 0; y < frame.rows; ++y) {
      const uint8_t* p = frame.ptr<uint8_t>(y);
      const cv::Vec3f* med = median_.ptr<cv::Vec3f>(y);
      const cv::Vec3f* spr = spread_.ptr<cv::Vec3f>(y);
      uint8_t* o = first.ptr<uint8_t>(y);
      for (int x = 0; x < frame.cols; ++x) {
        float d = 0.0f;
        for (int c = 0; c < 3; ++c)
          d = std::max(d, std::abs(p[3 * x + c] * inv_gain - med[x][c]) / spr[x][c]);
        o[x] = d > t ? 255 : 0;
      }
    }
    gain = ratio_median(&first);
  }
  SegmentStats s;
  s.gain = gain;
  const cv::Mat raw = Classify(frame, gain, &s.shadow_pixels, &s.raw_foreground);
  Mask mask = Mask::FromMat(raw, source);
  if (options_.open_radius > 0) mask = Open(mask, options_.open_radius);
  if (options_.close_radius > 0) mask = Close(mask, options_.close_radius);
  const auto min_area = static_cast<int64_t>(
      std::lround(options_.min_area_fraction * static_cast<double>(frame.total())));
  if (min_area > 1) mask = RemoveSmallComponents(mask, min_area);
  if (stats) *stats = s;
  return mask;
}

}  // namespace umbra::image
