#include "umbra/image/row_spans.h"

#include <algorithm>
#include <string>

namespace umbra::image {

void RowSpans::Reset(int width, int height) {
  if (width < 0 || height < 0) {
    throw InputError(
        "spans", "",
        "size " + std::to_string(width) + "x" + std::to_string(height) + " is negative");
  }
  width_ = width;
  height_ = height;
  // Only [ymin, ymax + 1] of these is ever read, after Normalize() wrote it: no need to clear.
  row_start_.resize(static_cast<size_t>(height) + 1);
  cursor_.resize(static_cast<size_t>(height));
  Clear();
}

void RowSpans::AddRowBounds(int y0, int n, const float* lo, const float* hi) {
  UMBRA_CHECK(y0 >= 0 && y0 + n <= height_, "AddRowBounds: rows outside the image");
  if (n <= 0) return;
  const size_t old = raw_.size();
  raw_.resize(old + static_cast<size_t>(n));
  Entry* out = raw_.data() + old;
  int count = 0;
  const float width = static_cast<float>(width_);
  for (int i = 0; i < n; ++i) {
    // Clamped to [-1, width] first, so that far-off crossings cannot overflow the conversion,
    // and shifted by one so that truncation rounds down: pixel centres in [l, r] are
    // [ceil(l), floor(r)], the half-open span [ceil(l + 1) - 1, floor(r + 1)).
    const float l = std::clamp(lo[i], -1.0f, width) + 1.0f;
    const float r = std::clamp(hi[i], -1.0f, width) + 1.0f;
    const int lt = static_cast<int>(l);
    const int x0 = std::max(lt + (l > static_cast<float>(lt)) - 1, 0);
    const int x1 = std::min(static_cast<int>(r), width_);
    out[count] = {y0 + i, {x0, x1}};
    count += x0 < x1;
  }
  raw_.resize(old + static_cast<size_t>(count));
  if (count > 0) {
    ymin_ = std::min(ymin_, out[0].y);
    ymax_ = std::max(ymax_, out[count - 1].y);
    normalized_ = false;
  }
}

void RowSpans::Normalize() {
  if (normalized_) return;
  // Counting sort of the raw spans by row into spans_.
  int32_t* start = row_start_.data();
  std::fill(start + ymin_, start + ymax_ + 2, 0);
  for (const Entry& e : raw_) ++start[e.y + 1];
  for (int y = ymin_; y <= ymax_; ++y) start[y + 1] += start[y];
  std::copy(start + ymin_, start + ymax_ + 1, cursor_.data() + ymin_);
  if (spans_.size() < raw_.size()) spans_.resize(raw_.size());
  for (const Entry& e : raw_) spans_[cursor_[e.y]++] = e.span;

  // Per row: insertion sort by x0, then merge in place, compacting towards the front.
  Span* s = spans_.data();
  int32_t write = 0;
  int32_t begin = start[ymin_];
  for (int y = ymin_; y <= ymax_; ++y) {
    const int32_t end = start[y + 1];
    if (end - begin > 32) {
      std::sort(s + begin, s + end, [](const Span& a, const Span& b) { return a.x0 < b.x0; });
    }
    for (int32_t i = begin + 1; i < end; ++i) {
      const Span v = s[i];
      int32_t j = i - 1;
      while (j >= begin && s[j].x0 > v.x0) {
        s[j + 1] = s[j];
        --j;
      }
      s[j + 1] = v;
    }
    start[y] = write;
    for (int32_t i = begin; i < end; ++i) {
      if (write > start[y] && s[i].x0 <= s[write - 1].x1) {
        s[write - 1].x1 = std::max(s[write - 1].x1, s[i].x1);
      } else {
        s[write++] = s[i];
      }
    }
    begin = end;
  }
  start[ymax_ + 1] = write;
  num_merged_ = static_cast<size_t>(write);
  normalized_ = true;
}

int64_t RowSpans::Count() const {
  UMBRA_CHECK(normalized_, "RowSpans::Count before Normalize()");
  int64_t n = 0;
  for (size_t i = 0; i < num_merged_; ++i) n += spans_[i].length();
  return n;
}

}  // namespace umbra::image
