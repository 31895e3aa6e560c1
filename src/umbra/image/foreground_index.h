// The hot-path shape error (Eq. 4.26) of a rendered silhouette against a foreground mask.
//
// ForegroundIndex is built once per camera and frame from the observed foreground F (and an
// optional mask of blocked pixels B, thesis 5.2). It keeps per row a prefix count of F, so the
// F-pixels in [x0, x1) of row y are two lookups. For a silhouette P given as merged per-row
// spans (RowSpans), COUNT(P) and COUNT(P AND F) then take O(spans), and
//   COUNT(XOR(P, F)) = COUNT(F) + COUNT(P) - 2 COUNT(P AND F)   (Eq. 4.26)
// never touches a pixel outside P. With B, the error counts only pixels outside B, from prefix
// counts of F AND NOT B and of NOT B. B is "set = ignored": the thesis's blocking layer I_B
// (set = processed, Eq. 5.5-5.6) is NOT(B).
//
// The estimators' hot path skips RowSpans::Normalize: CountShapeOfUnion paints the raw,
// overlapping spans of the convex pieces into bit-packed rows and counts with popcount against
// bit planes of F (and of NOT B), which the index keeps too; painting is order-independent, so
// no per-row sort and merge is needed.
//
// Memory: 2 bytes per pixel for F, 4 more with B, and 1 or 2 bits. Widths above 65535 are
// rejected.
// A built index is read-only: share one per camera between threads, each with its own RowSpans.
// Measured (bench/bench_mask.cc): XorCount of a person-sized silhouette takes 0.2 / 0.33 /
// 0.86 us at 384x288 / 640x480 / 1920x1080 (143 / 239 / 539 spans); CountShapeOfUnion of the
// same spans with the overlaps of three pieces 0.53 / 0.81 / 2.0 us, where adding them and
// Normalize before XorCount take 1.0 / 1.7 / 3.9 us; Build (prefix counts and bit planes) 43 /
// 118 / 730 us.
#pragma once

#include <cstdint>
#include <vector>

#include "umbra/image/mask.h"
#include "umbra/image/row_spans.h"

namespace umbra::image {

// Pixel counts of a silhouette P against F (all pixels, or only those outside B).
struct ShapeCounts {
  int64_t p = 0;   // COUNT(P)
  int64_t pf = 0;  // COUNT(AND(P, F))
  int64_t f = 0;   // COUNT(F)

  // COUNT(XOR(P, F)), Eq. 4.26.
  int64_t Xor() const { return f + p - 2 * pf; }
  // Sums cameras (the thesis's stitched multi-camera COUNT, 4.3).
  ShapeCounts& operator+=(const ShapeCounts& o) {
    p += o.p;
    pf += o.pf;
    f += o.f;
    return *this;
  }
};

// Per-thread bit rows for CountShapeOfUnion: all zero between calls.
class UnionScratch {
 public:
  UnionScratch() = default;

 private:
  friend ShapeCounts CountShapeOfUnion(const RowSpans& p, const ForegroundIndex& f,
                                       UnionScratch& scratch);
  std::vector<uint64_t> bits_;
  int words_ = 0;
};

class ForegroundIndex {
 public:
  ForegroundIndex() = default;
  explicit ForegroundIndex(const Mask& foreground) { Build(foreground); }
  ForegroundIndex(const Mask& foreground, const Mask& blocked) { Build(foreground, blocked); }

  // (Re)builds from F, reusing memory. O(pixels). Throws InputError when width > 65535.
  void Build(const Mask& foreground);
  // Same with blocked pixels B; throws InputError when the sizes of F and B differ.
  void Build(const Mask& foreground, const Mask& blocked);

  int width() const { return width_; }
  int height() const { return height_; }
  bool has_blocked() const { return has_blocked_; }
  // COUNT(F) and COUNT(F AND NOT B) (equal without B).
  int64_t count() const { return count_; }
  int64_t count_unblocked() const { return count_unblocked_; }

  // F-pixels in [x0, x1) of row y; requires 0 <= x0 <= x1 <= width, 0 <= y < height (unchecked).
  int CountF(int y, int x0, int x1) const {
    const uint16_t* row = f_.data() + static_cast<size_t>(y) * stride_;
    return row[x1] - row[x0];
  }
  // The same for F AND NOT B, and for NOT B (without B: F, and x1 - x0).
  int CountFUnblocked(int y, int x0, int x1) const {
    if (!has_blocked_) return CountF(y, x0, x1);
    const Prefix2* row = u_.data() + static_cast<size_t>(y) * stride_;
    return row[x1].f_not_b - row[x0].f_not_b;
  }
  int CountUnblocked(int y, int x0, int x1) const {
    if (!has_blocked_) return x1 - x0;
    const Prefix2* row = u_.data() + static_cast<size_t>(y) * stride_;
    return row[x1].not_b - row[x0].not_b;
  }

 private:
  friend ShapeCounts CountShapeUnblocked(const RowSpans& p, const ForegroundIndex& f);
  friend ShapeCounts CountShape(const RowSpans& p, const ForegroundIndex& f);
  friend ShapeCounts CountShapeOfUnion(const RowSpans& p, const ForegroundIndex& f,
                                       UnionScratch& scratch);
  void BuildBitPlanes(const Mask& f_not_b, const Mask* not_b);

  // Both prefix counts of the restricted error side by side: one cache line per lookup.
  struct Prefix2 {
    uint16_t f_not_b;
    uint16_t not_b;
  };

  int width_ = 0;
  int height_ = 0;
  size_t stride_ = 1;  // width + 1 entries per row; entry x counts [0, x)
  bool has_blocked_ = false;
  int64_t count_ = 0;
  int64_t count_unblocked_ = 0;
  std::vector<uint16_t> f_;
  std::vector<Prefix2> u_;
  // Bit planes (64 pixels a word, words_ per row): F AND NOT B, and NOT B (empty without B).
  int words_ = 0;
  std::vector<uint64_t> f_bits_, not_b_bits_;
};

// COUNT(P), COUNT(P AND F), COUNT(F) over the whole image. `p` must be normalized and have the
// size of `f` (InputError otherwise). O(spans of p).
ShapeCounts CountShape(const RowSpans& p, const ForegroundIndex& f);
// The same restricted to pixels outside B (equal to CountShape when f has no B).
ShapeCounts CountShapeUnblocked(const RowSpans& p, const ForegroundIndex& f);

// CountShapeUnblocked of the union of the spans added to `p`, normalized or not (overlapping
// spans count once). O(spans + rows x words spanned), no sort. `p` must have the size of `f`.
ShapeCounts CountShapeOfUnion(const RowSpans& p, const ForegroundIndex& f, UnionScratch& scratch);

// Eq. 4.26 for one camera: COUNT(XOR(P, F)).
inline int64_t XorCount(const RowSpans& p, const ForegroundIndex& f) {
  return CountShape(p, f).Xor();
}
// Eq. 4.26 after blocking (Eq. 5.5-5.6): COUNT(AND(XOR(P, F), NOT B)).
inline int64_t XorCountUnblocked(const RowSpans& p, const ForegroundIndex& f) {
  return CountShapeUnblocked(p, f).Xor();
}

}  // namespace umbra::image
