#include "umbra/image/morphology.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <string>

#include "umbra/image/bit_mask.h"
#include "umbra/image/mask_builder.h"
#include "umbra/util/error.h"

namespace umbra::image {

std::vector<int> StructuringElementHalfWidths(StructuringElement shape, int radius) {
  if (radius < 0) {
    throw InputError("mask", "",
                     "structuring element radius " + std::to_string(radius) + " is negative");
  }
  std::vector<int> h(static_cast<size_t>(2 * radius + 1), radius);
  if (shape == StructuringElement::kDisc) {
    // The expression of cv::getStructuringElement(MORPH_ELLIPSE), so that both agree exactly.
    const double inv_r2 = radius ? 1.0 / (static_cast<double>(radius) * radius) : 0.0;
    for (int dy = -radius; dy <= radius; ++dy) {
      h[dy + radius] = cvRound(radius * std::sqrt((radius * radius - dy * dy) * inv_r2));
    }
  }
  return h;
}

namespace internal {

Mask DilateRuns(const Mask& a, int radius, StructuringElement shape) {
  const std::vector<int> h = StructuringElementHalfWidths(shape, radius);
  if (radius == 0) return a;
  const int w = a.width(), height = a.height();
  MaskBuilder out(w, height, a.num_runs() + static_cast<size_t>(height));
  std::vector<Span> scratch;
  for (int y = 0; y < height; ++y) {
    // Output row y = union over dy of row y + dy widened by h(dy).
    scratch.clear();
    const int y0 = std::max(0, y - radius), y1 = std::min(height - 1, y + radius);
    for (int yy = y0; yy <= y1; ++yy) {
      const int hw = h[yy - y + radius];
      for (const Span& r : a.Row(yy)) {
        scratch.push_back({std::max(0, r.x0 - hw), std::min(w, r.x1 + hw)});
      }
    }
    std::sort(scratch.begin(), scratch.end(),
              [](const Span& p, const Span& q) { return p.x0 < q.x0; });
    for (const Span& s : scratch) out.Push(s.x0, s.x1);
    out.EndRow();
  }
  return out.Finish();
}

bool PreferBits(const Mask& a) {
  const int64_t words = static_cast<int64_t>(a.height()) * ((a.width() + 63) / 64);
  return static_cast<int64_t>(a.num_runs()) * 8 > words;
}

}  // namespace internal

namespace {

using internal::BitMask;

// Bit-packed erosion by duality, as Erode below.
BitMask ErodeBits(const BitMask& a, int radius, StructuringElement shape) {
  return internal::Not(internal::Dilate(internal::Not(a), radius, shape));
}

}  // namespace

Mask Dilate(const Mask& a, int radius, StructuringElement shape) {
  StructuringElementHalfWidths(shape, radius);  // checks the radius
  if (radius == 0) return a;
  if (internal::PreferBits(a)) {
    return internal::Dilate(BitMask::FromMask(a), radius, shape).ToMask();
  }
  return internal::DilateRuns(a, radius, shape);
}

Mask Erode(const Mask& a, int radius, StructuringElement shape) {
  StructuringElementHalfWidths(shape, radius);
  if (radius == 0) return a;
  if (internal::PreferBits(a)) return ErodeBits(BitMask::FromMask(a), radius, shape).ToMask();
  // Duality; outside pixels are clear in Not(a), hence count as set for the erosion.
  return Not(internal::DilateRuns(Not(a), radius, shape));
}

Mask Open(const Mask& a, int radius, StructuringElement shape) {
  StructuringElementHalfWidths(shape, radius);
  if (radius == 0) return a;
  if (internal::PreferBits(a)) {  // both steps on bits: convert once
    const BitMask eroded = ErodeBits(BitMask::FromMask(a), radius, shape);
    return internal::Dilate(eroded, radius, shape).ToMask();
  }
  return Dilate(Erode(a, radius, shape), radius, shape);
}

Mask Close(const Mask& a, int radius, StructuringElement shape) {
  StructuringElementHalfWidths(shape, radius);
  if (radius == 0) return a;
  if (internal::PreferBits(a)) {
    const BitMask dilated = internal::Dilate(BitMask::FromMask(a), radius, shape);
    return ErodeBits(dilated, radius, shape).ToMask();
  }
  return Erode(Dilate(a, radius, shape), radius, shape);
}

}  // namespace umbra::image
