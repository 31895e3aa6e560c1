// A per-pixel statistical background model for colour cameras (thesis 4.3: foreground masks from
// colour video). Not the codebook model of Kim et al.; this is the simpler robust-Gaussian one.
//
// Train: per pixel and channel, the median of an empty-scene clip and a robust spread
// (MAD * 1.4826, floored at Options::min_spread to absorb sensor noise and JPEG).
// Segment: (1) the frame's global gain is estimated as the median of sum(frame)/sum(median)
// over all pixels, then refined over the pixels a first pass classifies as background, and
// divided out; (2) a pixel is foreground when max over channels of |x - median| / spread exceeds
// Options::threshold, unless it is a cast shadow: its brightness ratio to the median lies in
// [shadow_min_ratio, shadow_max_ratio] and it fits ratio * median within shadow_threshold
// spreads per channel (unchanged chromaticity); (3) morphology (Open r=open_radius, Close
// r=close_radius) and removal of components smaller than min_area_fraction of the image.
//
// Errors: an empty training set, frames that are not CV_8UC3 or differ in size, and segmenting
// a frame of another size or type (or before training) throw umbra::InputError naming the
// source ("background" unless given) and what was expected.
// Const member functions may be called concurrently.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "umbra/image/mask.h"

namespace umbra::image {

class BackgroundModel {
 public:
  struct Options {
    double min_spread = 3.0;        // grey levels; floor of MAD * 1.4826
    double threshold = 4.0;         // foreground: max_c |x - median| / spread above this
    double shadow_min_ratio = 0.4;  // shadow: brightness ratio to the median in this range ...
    double shadow_max_ratio = 0.95;
    double shadow_threshold = 4.0;  // ... and max_c |x - ratio * median| / spread below this
    bool compensate_gain = true;    // estimate and divide out a global gain
    int open_radius = 1;            // morphology (square elements); 0 skips
    int close_radius = 2;
    double min_area_fraction = 5e-4;  // smaller components (share of w*h pixels) are dropped
  };

  // What Segment measured (optional output).
  struct SegmentStats {
    double gain = 1.0;           // the estimated global gain (1 without compensation)
    int64_t raw_foreground = 0;  // foreground pixels before morphology
    int64_t shadow_pixels = 0;   // pixels classified as cast shadow
  };

  BackgroundModel() = default;
  explicit BackgroundModel(const Options& options) : options_(options) {}

  // Learns median and spread from the empty-scene clip (BGR CV_8UC3, all one size). Errors name
  // `source`. Replaces an earlier training.
  void Train(const std::vector<cv::Mat>& background_frames,
             const std::string& source = "background");

  // The foreground mask of `frame` (BGR CV_8UC3 of the training size).
  Mask Segment(const cv::Mat& frame, SegmentStats* stats = nullptr,
               const std::string& source = "background") const;

  bool trained() const { return !median_.empty(); }
  int width() const { return median_.cols; }
  int height() const { return median_.rows; }
  const Options& options() const { return options_; }
  // Per-pixel median and spread, CV_32FC3.
  const cv::Mat& median() const { return median_; }
  const cv::Mat& spread() const { return spread_; }

 private:
  // Raw classification (255 foreground) with gain `gain`; counts shadow and foreground pixels.
  cv::Mat Classify(const cv::Mat& frame, double gain, int64_t* shadow, int64_t* foreground) const;

  Options options_;
  cv::Mat median_;      // CV_32FC3
  cv::Mat spread_;      // CV_32FC3
  cv::Mat median_sum_;  // CV_32FC1: sum of the median's channels
};

}  // namespace umbra::image
