// Binary region masks (thesis 4.3, Eq. 4.20-4.25) stored as run-length rows.
//
// A Mask is a width x height binary image. Each row holds its set pixels as sorted, disjoint,
// non-adjacent half-open runs [x0, x1) (the thesis's "chords"), all rows in one flat array plus
// row offsets; the form is canonical, so == compares pixels. Operations cost O(runs), not
// O(pixels): for silhouettes they grow with the image height rather than its area (Table 4.1).
// Measured (bench/bench_mask.cc, COUNT(XOR) of two silhouettes at 384x288 / 640x480 /
// 1920x1080): run-length 0.6 / 1.0 / 2.2 us, bit-packed rows 0.6 / 1.6 / 11 us, cv::Mat 3.6 /
// 10 / 99 us. Bit-packed rows win only on raw segmentation noise (thousands of runs), which is
// why morphology switches to them internally for such masks (morphology.h).
//
// Errors: combining masks of different sizes throws umbra::InputError (source "mask"): masks
// come from user data (videos, blocking layers), so a mismatch is a configuration error.
// Const member functions may be called concurrently.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

namespace umbra::image {

// A half-open pixel interval [x0, x1) of one row.
struct Span {
  int32_t x0 = 0;
  int32_t x1 = 0;

  int32_t length() const { return x1 - x0; }
  friend bool operator==(const Span&, const Span&) = default;
};

class RowSpans;

class Mask {
 public:
  // A 0 x 0 mask.
  Mask() = default;
  // An all-clear width x height mask. Throws InputError when a size is negative.
  Mask(int width, int height);
  // An all-set width x height mask.
  static Mask Full(int width, int height);

  // From a CV_8UC1 image, nonzero = set. Throws InputError (source `source`) for other types or
  // an image with more than one channel. O(pixels).
  static Mask FromMat(const cv::Mat& image, const std::string& source = "mask");
  // A CV_8UC1 image with set pixels `value`, clear pixels 0.
  cv::Mat ToMat(uint8_t value = 255) const;

  // From spans (normalized or not; clipped to the RowSpans' size, see RowSpans::Add).
  static Mask FromSpans(const RowSpans& spans);

  int width() const { return width_; }
  int height() const { return height_; }

  // The runs of row y (0 <= y < height), sorted, disjoint and non-adjacent.
  std::span<const Span> Row(int y) const {
    return {runs_.data() + row_start_[y], runs_.data() + row_start_[y + 1]};
  }
  // Total number of runs (the cost measure of all operations).
  size_t num_runs() const { return runs_.size(); }
  bool Get(int x, int y) const;

  // COUNT (Eq. 4.25): the number of set pixels. O(runs).
  int64_t Count() const;
  // True when no pixel is set.
  bool None() const { return runs_.empty(); }
  // Smallest rectangle holding all set pixels; an empty cv::Rect() when none is set.
  cv::Rect BoundingBox() const;

  // Sets [x0, x1) of row y; the part outside the image is ignored (rows outside are dropped).
  // O(runs of the mask): for many spans use Fill(const RowSpans&).
  void Fill(int y, int x0, int x1);
  // Sets all spans (clipped as above). Throws InputError when the sizes differ. O(runs + spans).
  void Fill(const RowSpans& spans);

  // Same size and same pixels (the representation is canonical).
  friend bool operator==(const Mask&, const Mask&) = default;

 private:
  friend class MaskBuilder;

  int width_ = 0;
  int height_ = 0;
  std::vector<Span> runs_;
  std::vector<int32_t> row_start_ = {0};  // height_ + 1 offsets into runs_
};

// Pixelwise operators (Eq. 4.20-4.24); binary ones throw InputError when the sizes differ.
Mask And(const Mask& a, const Mask& b);   // Eq. 4.20
Mask Or(const Mask& a, const Mask& b);    // Eq. 4.21
Mask Diff(const Mask& a, const Mask& b);  // Eq. 4.22: a AND NOT b
Mask Xor(const Mask& a, const Mask& b);   // Eq. 4.23
Mask Not(const Mask& a);                  // Eq. 4.24

// COUNT(AND(a, b)) and COUNT(XOR(a, b)) (Eq. 4.26) without building the result.
int64_t CountAnd(const Mask& a, const Mask& b);
int64_t CountXor(const Mask& a, const Mask& b);

// Throws InputError("mask", "", "sizes WxH and WxH differ") unless a and b have the same size.
void CheckSameSize(const Mask& a, const Mask& b);

}  // namespace umbra::image
