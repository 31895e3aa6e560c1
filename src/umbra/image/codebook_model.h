// The codebook background model of Kim, Chalidabhongse, Harwood and Davis ("Real-time
// foreground-background segmentation using codebook model", Real-Time Imaging 11(3), 2005), the
// segmentation the thesis uses for its foreground masks I_F (thesis 4.3).
//
// Every pixel keeps a short list of codewords, each an RGB mean v with the brightness range
// [I_min, I_max] it was seen with, a frequency f, its maximum negative run-length lambda (MNRL:
// the longest stretch of frames it was not seen) and the frames p, q of its first and last match.
// A sample x matches a codeword when
//   colordist(x, v) = sqrt(|x|^2 - <x, v>^2 / |v|^2) <= epsilon         (colour distortion)
//   I_low <= |x| <= I_hi, I_low = alpha I_max, I_hi = min(beta I_max, I_min / alpha)
// (brightness). A match darker than I_min is a cast shadow, one brighter than I_max a
// highlight: both are background, only their brightness changed.
//
// Train: the construction algorithm over the empty-scene clip (epsilon_train), the MNRL wrapped
// around the clip's end, then the temporal filter that drops codewords with lambda > N/2 (an
// object passing through the clip is seen for fewer than half of its frames). Up to
// max_codewords - 1 of the most frequent survivors are kept, leaving a slot for absorbing.
//
// Segment: a pixel is background when it matches a codeword of the model M (epsilon_detect).
// With `layered` on, the layered model of the paper: a foreground pixel is matched against (or
// added to) a small cache codebook H; cache codewords not seen for cache_frames (T_H) frames
// are forgotten, those present for absorb_frames (T_add) frames (an object that came to rest)
// move into M, and codewords absorbed into M that go unmatched for delete_frames (T_delete)
// frames are deleted again. The trained codewords are never deleted: the tracked person may
// hide the empty scene for long. Frame numbers are the clock, so the masks depend on the
// sequence of (frame number, frame) pairs seen since training; the same sequence gives the same
// masks. `adapt` also applies the paper's update to the matched codewords of M (running mean of
// v, I_min/I_max widened); it is off by default because [I_min, I_max] only ever widens, which
// turns shadows into foreground once highlights raised I_max (I_low = alpha I_max), and the
// gain compensation below already follows the camera.
//
// Gain: a global gain g (a camera's slow exposure drift) is measured per frame as the median of
// |x| / |v| over a sparse grid of pixels whose colour matches their most frequent codeword, and
// the brightness range is scaled by it (and epsilon with it: colordist scales with |x|). With
// the drift divided out, beta can be tight (1.05 rather than Kim's 1.1..1.5): a white door in
// front of a grey wall is then not taken for a highlight of the wall.
//
// Two additions to the paper, both on by default (docs/segmentation.md):
//  * scale_darker: the colour bound is colordist <= min(eps2, eps_s |x| / |v|): it shrinks with
//    the brightness in deep shadows. A cast shadow keeps the chromaticity of what it falls on
//    (colordist is then noise plus a tint of the ambient light that grows with the shadow's
//    depth), whereas a dark object of a nearby hue has a colordist that shrinks with its
//    brightness and would pass the absolute bound as a "shadow" (black trousers in front of a
//    dark brown cupboard). The price: in deep shadows camera noise (absolute) meets a smaller
//    bound, so noisy cameras see more false foreground there. Two epsilons because the two
//    sides need different margins: an unshadowed sample (|x| near g |v|) differs from its
//    codeword by camera noise only (colordist below 4 grey levels in the studio recordings), so
//    eps2 = 6.5 can be tight and a grey shirt in front of a grey wall (colordist 6..10) stays
//    foreground; a shadow's tint needs eps_s = 10 (eps_s |x| / |v| takes over below
//    |x| / |v| = eps2 / eps_s = 0.65). With eps_s = eps2 this is the bound eps2 min(1, |x| / |v|).
//  * neighbours: a pixel that matches none of its own codewords may match a trained codeword of
//    one of its 8 neighbours. A camera that moved by a pixel between the empty-scene clip and
//    the recording (the real studio's cameras did) otherwise turns every sharp edge of the room
//    into a line of foreground.
//
// Memory layout: per pixel at most max_codewords codewords of M and cache_codewords of H in
// fixed slots, stored slot-major (slot k of every pixel contiguous), each split into the fields
// every test reads (v and the two brightness bounds, 12 bytes in 1/64 grey levels) and those
// only an update touches. The colour and brightness tests run in exact 64-bit integer
// arithmetic. About 180 bytes per pixel for the default slot counts (57 MB at 644x486).
//
// Errors: an empty training set, frames that are not CV_8UC3 or differ in size, segmenting before
// training, a frame of another size or type, and (with `layered`) frame numbers that do not
// increase throw umbra::InputError naming the source and what was expected. Invalid options
// throw InputError(source "codebook").
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "umbra/image/mask.h"

namespace umbra::image {

class CodebookModel {
 public:
  struct Options {
    double epsilon_train = 8.0;  // eps1, colour distortion while training (grey levels)
    // eps2, colour distortion while segmenting. 10 = eps_s: one bound, 10 min(1, |x| / |v|).
    // A tighter eps2 (6.5) segments clean, low-noise cameras better (docs/experiments.md,
    // "Segmentation methods") but adds false foreground on the noisier real cameras.
    double epsilon_detect = 10.0;
    double epsilon_shadow = 10.0;  // with scale_darker: the bound eps_s |x| / |v| of darker samples
    double alpha = 0.45;           // I_low = alpha I_max: the darkest shadow still background
    double beta = 1.05;            // I_hi = min(beta I_max, I_min / alpha)
    int max_codewords = 4;         // slots of M per pixel (1..15); training keeps at most this - 1
    int cache_codewords = 2;       // slots of H per pixel (1..15)
    bool compensate_gain = true;   // measure and divide out a global gain per frame
    bool scale_darker = true;      // colour bound min(eps2, eps_s |x| / |v|), not eps2 alone
    bool neighbours = true;        // a pixel may match the codewords of its 8 neighbours
    bool layered = true;           // the cache codebook H and its absorption into M
    bool adapt = false;            // Kim's running update of the matched codewords of M
    int absorb_frames = 1500;      // T_add: frames in H before a codeword moves into M
    int cache_frames = 50;         // T_H: a cache codeword unseen for longer is forgotten
    int delete_frames = 1500;      // T_delete: an absorbed codeword unseen for longer is deleted
  };

  // What one Segment call found (optional output).
  struct Stats {
    double gain = 1.0;
    int64_t foreground = 0;  // pixels matching no codeword of M
    int64_t shadow = 0;      // background pixels darker than their codeword's I_min
    int64_t highlight = 0;   // background pixels brighter than its I_max
    int64_t absorbed = 0;    // cache codewords moved into M in this frame
  };

  CodebookModel() = default;
  // Throws InputError(source "codebook") for options out of range.
  explicit CodebookModel(const Options& options);

  // Builds M from the empty-scene clip (BGR CV_8UC3, all one size); replaces any earlier model
  // and empties the cache. Errors name `source`.
  void Train(const std::vector<cv::Mat>& background_frames,
             const std::string& source = "background");

  // The raw foreground of `frame` (BGR CV_8UC3 of the training size), before any morphology.
  // With `layered`, `frame_index` must exceed that of the previous call since training.
  Mask Segment(const cv::Mat& frame, int frame_index, Stats* stats = nullptr,
               const std::string& source = "background");

  bool trained() const { return width_ > 0; }
  int width() const { return width_; }
  int height() const { return height_; }
  const Options& options() const { return options_; }
  // Codewords of M at pixel (x, y), and of them the trained ones; codewords of the cache H.
  int NumCodewords(int x, int y) const;
  int NumTrainedCodewords(int x, int y) const;
  int NumCacheCodewords(int x, int y) const;
  // The colour of every pixel's most frequent trained codeword (BGR CV_32FC3): the empty scene.
  const cv::Mat& background() const { return background_; }

  // Fixed-point codeword fields (public for the implementation's helpers).
  struct Test {          // what every match test reads, 1/64 grey levels
    uint16_t v[3];       // B, G, R mean
    uint16_t low, high;  // I_low, I_hi
    uint16_t i_min;      // I_min (tells shadows apart)
  };
  struct Record {           // what an update reads and writes
    uint16_t i_min, i_max;  // 1/64 grey levels
    uint32_t f;             // frequency
    int32_t p, q;           // first and last matching frame
  };

 private:
  size_t Slot(int k, size_t pixel) const { return static_cast<size_t>(k) * num_pixels_ + pixel; }
  double EstimateGain(const cv::Mat& frame) const;

  Options options_;
  int width_ = 0, height_ = 0;
  size_t num_pixels_ = 0;
  bool any_segmented_ = false;
  int last_index_ = 0;
  // M: max_codewords slots; H: cache_codewords slots; slot-major.
  std::vector<Test> model_test_, cache_test_;
  std::vector<Record> model_record_, cache_record_;
  std::vector<uint8_t> num_model_, num_trained_, num_cache_;
  cv::Mat background_;
};

}  // namespace umbra::image
