#include "umbra/image/mask.h"

#include <algorithm>
#include <climits>
#include <cstring>

#include "umbra/image/mask_builder.h"
#include "umbra/image/row_spans.h"
#include "umbra/util/error.h"

namespace umbra::image {
namespace {

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// One row of a binary operator by a sweep over both rows' run boundaries; `op(in_a, in_b)` is
// the output pixel value. Emits canonical runs (merged, non-adjacent).
template <typename Op>
void CombineRow(std::span<const Span> a, std::span<const Span> b, Op op, MaskBuilder& out) {
  size_t ia = 0, ib = 0;
  bool in_a = false, in_b = false, cur = false;
  int32_t start = 0;
  while (true) {
    const int32_t xa = ia < a.size() ? (in_a ? a[ia].x1 : a[ia].x0) : INT32_MAX;
    const int32_t xb = ib < b.size() ? (in_b ? b[ib].x1 : b[ib].x0) : INT32_MAX;
    const int32_t x = std::min(xa, xb);
    if (x == INT32_MAX) break;
    if (xa == x) {
      if (in_a) ++ia;
      in_a = !in_a;
    }
    if (xb == x) {
      if (in_b) ++ib;
      in_b = !in_b;
    }
    const bool s = op(in_a, in_b);
    if (s != cur) {
      if (s) {
        start = x;
      } else {
        out.Push(start, x);
      }
      cur = s;
    }
  }
}

template <typename Op>
Mask Combine(const Mask& a, const Mask& b, Op op) {
  CheckSameSize(a, b);
  MaskBuilder out(a.width(), a.height(), a.num_runs() + b.num_runs());
  for (int y = 0; y < a.height(); ++y) {
    CombineRow(a.Row(y), b.Row(y), op, out);
    out.EndRow();
  }
  return out.Finish();
}

int64_t CountAndRow(std::span<const Span> a, std::span<const Span> b) {
  int64_t n = 0;
  size_t ia = 0, ib = 0;
  while (ia < a.size() && ib < b.size()) {
    const int32_t lo = std::max(a[ia].x0, b[ib].x0);
    const int32_t hi = std::min(a[ia].x1, b[ib].x1);
    if (hi > lo) n += hi - lo;
    if (a[ia].x1 < b[ib].x1) {
      ++ia;
    } else {
      ++ib;
    }
  }
  return n;
}

}  // namespace

void CheckSameSize(const Mask& a, const Mask& b) {
  if (a.width() != b.width() || a.height() != b.height()) {
    throw InputError("mask", "",
                     "sizes " + SizeText(a.width(), a.height()) + " and " +
                         SizeText(b.width(), b.height()) + " differ");
  }
}

Mask::Mask(int width, int height) {
  if (width < 0 || height < 0) {
    throw InputError("mask", "", "size " + SizeText(width, height) + " is negative");
  }
  width_ = width;
  height_ = height;
  row_start_.assign(static_cast<size_t>(height) + 1, 0);
}

Mask Mask::Full(int width, int height) {
  Mask empty(width, height);  // checks the size
  MaskBuilder out(width, height, static_cast<size_t>(height));
  for (int y = 0; y < height; ++y) {
    out.Push(0, width);
    out.EndRow();
  }
  return out.Finish();
}

Mask Mask::FromMat(const cv::Mat& image, const std::string& source) {
  if (image.type() != CV_8UC1) {
    throw InputError(source, "",
                     "expected a single-channel 8-bit image (CV_8UC1), got type " +
                         std::to_string(image.type()) + " with " +
                         std::to_string(image.channels()) + " channel(s)");
  }
  const int w = image.cols, h = image.rows;
  MaskBuilder out(w, h);
  for (int y = 0; y < h; ++y) {
    const uint8_t* p = image.ptr<uint8_t>(y);
    int x = 0;
    while (x < w) {
      while (x < w && p[x] == 0) ++x;
      const int x0 = x;
      while (x < w && p[x] != 0) ++x;
      out.Push(x0, x);
    }
    out.EndRow();
  }
  return out.Finish();
}

cv::Mat Mask::ToMat(uint8_t value) const {
  cv::Mat image(height_, width_, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < height_; ++y) {
    uint8_t* p = image.ptr<uint8_t>(y);
    for (const Span& r : Row(y)) std::memset(p + r.x0, value, static_cast<size_t>(r.length()));
  }
  return image;
}

Mask Mask::FromSpans(const RowSpans& spans) {
  if (!spans.normalized()) {
    RowSpans copy = spans;
    copy.Normalize();
    return FromSpans(copy);
  }
  MaskBuilder out(spans.width(), spans.height(), spans.num_spans());
  for (int y = 0; y < spans.height(); ++y) {
    for (const Span& s : spans.Row(y)) out.Push(s.x0, s.x1);
    out.EndRow();
  }
  return out.Finish();
}

bool Mask::Get(int x, int y) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return false;
  const std::span<const Span> row = Row(y);
  // First run ending after x.
  auto it =
      std::upper_bound(row.begin(), row.end(), x, [](int v, const Span& r) { return v < r.x1; });
  return it != row.end() && it->x0 <= x;
}

int64_t Mask::Count() const {
  int64_t n = 0;
  for (const Span& r : runs_) n += r.length();
  return n;
}

cv::Rect Mask::BoundingBox() const {
  int y0 = -1, y1 = -1, x0 = INT_MAX, x1 = INT_MIN;
  for (int y = 0; y < height_; ++y) {
    const std::span<const Span> row = Row(y);
    if (row.empty()) continue;
    if (y0 < 0) y0 = y;
    y1 = y;
    x0 = std::min(x0, row.front().x0);
    x1 = std::max(x1, row.back().x1);
  }
  if (y0 < 0) return cv::Rect();
  return cv::Rect(x0, y0, x1 - x0, y1 - y0 + 1);
}

void Mask::Fill(int y, int x0, int x1) {
  if (y < 0 || y >= height_) return;
  x0 = std::max(x0, 0);
  x1 = std::min(x1, width_);
  if (x0 >= x1) return;
  // Runs of row y touching [x0, x1) (overlapping or adjacent) are replaced by their union.
  auto begin = runs_.begin() + row_start_[y];
  auto end = runs_.begin() + row_start_[y + 1];
  auto first = std::find_if(begin, end, [&](const Span& r) { return r.x1 >= x0; });
  auto last = std::find_if(first, end, [&](const Span& r) { return r.x0 > x1; });
  Span merged{x0, x1};
  if (first != last) {
    merged.x0 = std::min(merged.x0, first->x0);
    merged.x1 = std::max(merged.x1, (last - 1)->x1);
  }
  const int32_t delta = 1 - static_cast<int32_t>(last - first);
  auto pos = runs_.erase(first, last);
  runs_.insert(pos, merged);
  for (int yy = y + 1; yy <= height_; ++yy) row_start_[yy] += delta;
}

void Mask::Fill(const RowSpans& spans) {
  if (spans.width() != width_ || spans.height() != height_) {
    throw InputError("mask", "",
                     "sizes " + SizeText(width_, height_) + " and " +
                         SizeText(spans.width(), spans.height()) + " differ");
  }
  *this = Or(*this, FromSpans(spans));
}

Mask And(const Mask& a, const Mask& b) {
  return Combine(a, b, [](bool x, bool y) { return x && y; });
}
Mask Or(const Mask& a, const Mask& b) {
  return Combine(a, b, [](bool x, bool y) { return x || y; });
}
Mask Diff(const Mask& a, const Mask& b) {
  return Combine(a, b, [](bool x, bool y) { return x && !y; });
}
Mask Xor(const Mask& a, const Mask& b) {
  return Combine(a, b, [](bool x, bool y) { return x != y; });
}

Mask Not(const Mask& a) {
  MaskBuilder out(a.width(), a.height(), a.num_runs() + static_cast<size_t>(a.height()));
  for (int y = 0; y < a.height(); ++y) {
    int32_t x = 0;
    for (const Span& r : a.Row(y)) {
      out.Push(x, r.x0);
      x = r.x1;
    }
    out.Push(x, a.width());
    out.EndRow();
  }
  return out.Finish();
}

int64_t CountAnd(const Mask& a, const Mask& b) {
  CheckSameSize(a, b);
  int64_t n = 0;
  for (int y = 0; y < a.height(); ++y) n += CountAndRow(a.Row(y), b.Row(y));
  return n;
}

int64_t CountXor(const Mask& a, const Mask& b) {
  return a.Count() + b.Count() - 2 * CountAnd(a, b);  // Eq. 4.26 by inclusion-exclusion
}

}  // namespace umbra::image
