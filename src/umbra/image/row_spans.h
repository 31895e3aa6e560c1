// Per-row pixel spans of a rendered silhouette (the thesis's run-length chords, 4.3).
//
// A rasteriser Add()s [x0, x1) spans row by row, in any order and overlapping (one set per
// convex piece); Normalize() sorts and merges them per row so that every pixel is covered once.
// Storage is flat (one span array plus row offsets) and Clear()/Reset() keep their capacity, so
// refilling the same RowSpans allocates nothing once it has seen its largest silhouette.
//
// Clipping: spans are clipped to [0, width) x [0, height) when added; rows outside the image
// and spans that become empty are dropped silently (a silhouette may leave the image).
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "umbra/image/mask.h"
#include "umbra/util/error.h"

namespace umbra::image {

struct ShapeCounts;
class ForegroundIndex;
class UnionScratch;

class RowSpans {
 public:
  RowSpans() = default;
  // Empty spans for a width x height image. Throws InputError when a size is negative.
  RowSpans(int width, int height) { Reset(width, height); }

  // Drops all spans and sets the image size (reusing memory). Throws InputError as above.
  void Reset(int width, int height);
  // Drops all spans, keeping size and memory.
  void Clear() {
    raw_.clear();
    num_merged_ = 0;
    ymin_ = INT32_MAX;
    ymax_ = -1;
    normalized_ = true;
  }

  // Adds [x0, x1) to row y, clipped to the image (see the file comment).
  void Add(int y, int x0, int x1) {
    if (y < 0 || y >= height_) return;
    x0 = std::max(x0, 0);
    x1 = std::min(x1, width_);
    if (x0 >= x1) return;
    raw_.push_back({y, {x0, x1}});
    ymin_ = std::min(ymin_, y);
    ymax_ = std::max(ymax_, y);
    normalized_ = false;
  }

  // Adds, for the rows y0 .. y0 + n - 1, the pixels whose centres x satisfy lo[i] <= x <= hi[i]
  // (a rasteriser's bounds per row; none when lo[i] > hi[i]), clipped like Add. Rows must be
  // inside the image.
  void AddRowBounds(int y0, int n, const float* lo, const float* hi);

  // Appends all spans added to `other` (same size; before its Normalize or after), so that
  // spans rendered separately (e.g. per body part) can be combined cheaply.
  void Append(const RowSpans& other) {
    UMBRA_CHECK(other.width_ == width_ && other.height_ == height_, "RowSpans sizes differ");
    if (other.raw_.empty()) return;
    raw_.insert(raw_.end(), other.raw_.begin(), other.raw_.end());
    ymin_ = std::min(ymin_, other.ymin_);
    ymax_ = std::max(ymax_, other.ymax_);
    normalized_ = false;
  }

  // Sorts each row's spans and merges overlapping and adjacent ones. O(spans + rows spanned),
  // insertion sort per row (rows hold few spans). Needed before Row(), Count() and XorCount.
  void Normalize();
  bool normalized() const { return normalized_; }

  int width() const { return width_; }
  int height() const { return height_; }
  // Rows holding spans are within [ymin(), ymax()]; ymin() > ymax() when there are none.
  int ymin() const { return ymin_; }
  int ymax() const { return ymax_; }
  bool empty() const { return raw_.empty(); }
  // Spans after Normalize(); before it, the number added.
  size_t num_spans() const { return normalized_ ? num_merged_ : raw_.size(); }

  // The merged spans of row y (sorted, disjoint, non-adjacent); empty outside [ymin, ymax].
  // Requires normalized().
  std::span<const Span> Row(int y) const {
    UMBRA_CHECK(normalized_, "RowSpans::Row before Normalize()");
    if (y < ymin_ || y > ymax_) return {};
    return {spans_.data() + row_start_[y], spans_.data() + row_start_[y + 1]};
  }
  // COUNT of the covered pixels. Requires normalized().
  int64_t Count() const;

 private:
  friend ShapeCounts CountShape(const RowSpans& p, const ForegroundIndex& f);
  friend ShapeCounts CountShapeUnblocked(const RowSpans& p, const ForegroundIndex& f);
  friend ShapeCounts CountShapeOfUnion(const RowSpans& p, const ForegroundIndex& f,
                                       UnionScratch& scratch);

  struct Entry {
    int32_t y;
    Span span;
  };

  int width_ = 0;
  int height_ = 0;
  int ymin_ = INT32_MAX;
  int ymax_ = -1;
  bool normalized_ = true;
  std::vector<Entry> raw_;   // as added; kept so that Add after Normalize works
  std::vector<Span> spans_;  // [0, num_merged_): merged, grouped by row; only grows
  size_t num_merged_ = 0;
  std::vector<int32_t> row_start_;  // height + 1; valid on [ymin, ymax + 1]
  std::vector<int32_t> cursor_;     // height; scratch for the counting sort
};

}  // namespace umbra::image
