// Internal to umbra/image: bit-packed rows (64 pixels per word), the alternative to Mask's
// run-length rows. Every operation costs O(pixels / 64) whatever the content: morphology uses
// it for masks with many runs (morphology.h); bench/bench_mask.cc compares both.
#pragma once

#include <cstdint>
#include <vector>

#include "umbra/image/mask.h"
#include "umbra/image/morphology.h"

namespace umbra::image::internal {

class BitMask {
 public:
  BitMask() = default;
  BitMask(int width, int height);
  static BitMask FromMask(const Mask& m);
  Mask ToMask() const;

  int width() const { return width_; }
  int height() const { return height_; }
  int words_per_row() const { return words_; }
  // Bit i of word k is pixel 64 k + i; bits past the width are always 0.
  const uint64_t* row(int y) const { return bits_.data() + static_cast<size_t>(y) * words_; }
  uint64_t* row(int y) { return bits_.data() + static_cast<size_t>(y) * words_; }

  int64_t Count() const;

 private:
  int width_ = 0;
  int height_ = 0;
  int words_ = 0;
  std::vector<uint64_t> bits_;
};

// out = XOR(a, b) (out is resized, its memory reused); sizes must agree (UMBRA_CHECK).
void Xor(const BitMask& a, const BitMask& b, BitMask* out);
// COUNT(XOR(a, b)) in one pass.
int64_t CountXor(const BitMask& a, const BitMask& b);
// NOT (Eq. 4.24); bits past the width stay 0.
BitMask Not(const BitMask& a);
// Same element and border rules as umbra::image::Dilate.
BitMask Dilate(const BitMask& a, int radius, StructuringElement shape);

}  // namespace umbra::image::internal
