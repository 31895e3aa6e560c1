// Foreground segmentation of colour cameras behind one interface (thesis 4.3: the foreground
// masks I_F come from background subtraction against an empty-scene clip). Four methods,
// selected by name:
//   codebook  the codebook model of Kim et al. 2005 (codebook_model.h), the thesis's choice;
//   median    the per-pixel median / MAD model (background_model.h);
//   mog2      OpenCV's Gaussian mixture (cv::BackgroundSubtractorMOG2, Zivkovic 2004/2006);
//   knn       OpenCV's k-nearest-neighbour model (cv::BackgroundSubtractorKNN, Zivkovic 2006).
// Every method's raw foreground gets the same finish: an opening (radius open_radius, square),
// a closing (close_radius), the removal of components smaller than min_area_fraction of the
// image, then refine_passes passes of RefineBoundary against the method's empty-scene image
// (the outline put where the colour is nearer the person's than the background's). MOG2 and
// KNN mark shadows (their value 127); those count as background, and all methods take shadows
// down to the codebook's alpha (MOG2/KNN setShadowThreshold, the median model its own 0.4).
//
// Stateful methods: the codebook's layered update and MOG2/KNN (learning rate > 0 while
// segmenting) change their model with every frame, so a mask depends on the frames segmented
// before it. Segment must be called with increasing frame numbers; the same frames in the same
// order give the same masks (all four are deterministic). A caller that needs a frame out of
// order (a resumed run) trains again and replays the frames from the start
// (observe::ForegroundSource does). With `update` off all four are pure functions of the frame.
//
// Learning rates of MOG2 and KNN: training feeds the clip with OpenCV's automatic rate (1/n for
// the n-th frame, i.e. the plain average of the clip; `history` is at least the clip's length),
// KNN twice over so its sample sets fill; segmenting uses 1 / (absorb_seconds * fps) per frame,
// the rate that absorbs a static change in about the codebook's T_add, or 0 with `update` off.
//
// Errors (umbra::InputError): an unknown method (source `method_source`, naming the choices),
// options out of range, training with no frames, frames of another size or type than the clip,
// segmenting before training, and frame numbers that do not increase for a stateful method.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "umbra/image/background_model.h"
#include "umbra/image/codebook_model.h"
#include "umbra/image/mask.h"

namespace umbra::image {

// The method names MakeSegmenter accepts, and the default.
inline constexpr const char* kSegmentationMethods = "codebook|median|mog2|knn";
inline constexpr const char* kDefaultSegmentation = "codebook";

struct SegmenterOptions {
  // Clean-up of every method's raw foreground.
  int open_radius = 1;
  int close_radius = 1;
  double min_area_fraction = 5e-4;
  // Then the outline re-decided by RefineBoundary (window radius), refine_passes times (0: off).
  int refine_radius = 3;
  int refine_passes = 2;
  // Stateful update while segmenting (codebook layered model, MOG2/KNN learning); off: every
  // mask is a function of its frame alone.
  bool update = true;
  // Frame rate of the recording: turns the times below into frames.
  double fps = 25.0;
  // The codebook's T_add and T_delete (an object at rest becomes background after this long,
  // an absorbed one that left is forgotten after this long) and T_H (a cache codeword unseen
  // this long is dropped). Long, because a tracked person may sit still for a while.
  double absorb_seconds = 60.0;
  double cache_seconds = 2.0;
  // Method parameters (the codebook's absorb/cache/delete frames and layered flag are set from
  // the fields above; the median model's own clean-up is replaced by the common one).
  CodebookModel::Options codebook;
  BackgroundModel::Options median;
  double mog2_var_threshold = 16.0;    // squared Mahalanobis distance (OpenCV's default)
  double knn_dist2_threshold = 400.0;  // squared RGB distance (OpenCV's default)
};

class Segmenter {
 public:
  virtual ~Segmenter() = default;
  // The method's name (as MakeSegmenter takes it).
  virtual std::string_view name() const = 0;
  // Learns the empty scene (BGR CV_8UC3 frames of one size) and forgets any earlier state.
  // Errors name `source`.
  virtual void Train(const std::vector<cv::Mat>& background_frames,
                     const std::string& source = "background") = 0;
  // The cleaned foreground mask of `frame` (BGR CV_8UC3 of the clip's size), frame number
  // `frame_index`. Errors name `source`.
  virtual Mask Segment(const cv::Mat& frame, int frame_index,
                       const std::string& source = "background") = 0;
  // Whether Segment changes the model (then frames must come in increasing order).
  virtual bool stateful() const = 0;
};

// The segmenter called `method` (kSegmentationMethods). Throws InputError(method_source, ...)
// for another name and InputError for options out of range.
std::unique_ptr<Segmenter> MakeSegmenter(std::string_view method,
                                         const SegmenterOptions& options = {},
                                         const std::string& method_source = "--segmentation");

// Throws InputError(source) unless `method` is one of kSegmentationMethods.
void CheckSegmentationMethod(std::string_view method, const std::string& source);

// The common clean-up (opening, closing, small components) of a raw foreground mask.
Mask CleanForeground(const Mask& raw, const SegmenterOptions& options);

// Re-decides the pixels within one pixel of the outline of `mask`: foreground when the frame's
// colour there is nearer to the mean colour of the mask's interior (eroded by one) within
// window_radius than to the background (CV_32FC3, times `gain`). Blur and chroma subsampling mix
// person and background at the outline; this puts the edge where the mix is half and half.
Mask RefineBoundary(const Mask& mask, const cv::Mat& frame, const cv::Mat& background, double gain,
                    int window_radius = 2);

}  // namespace umbra::image
