#include "umbra/image/foreground_index.h"

#include <algorithm>
#include <bit>
#include <string>

#include "umbra/util/error.h"

namespace umbra::image {
namespace {

constexpr int kMaxWidth = 65535;  // row prefix counts are uint16_t

// Calls set(x, c) with the prefix counts c = set pixels in [0, x) of `runs`, x = 0..width;
// returns the row's count.
template <typename Set>
int PrefixRow(std::span<const Span> runs, int width, Set set) {
  int c = 0, x = 0;
  set(0, 0);
  for (const Span& r : runs) {
    for (; x < r.x0; ++x) set(x + 1, c);
    for (; x < r.x1; ++x) set(x + 1, ++c);
  }
  for (; x < width; ++x) set(x + 1, c);
  return c;
}

void CheckWidth(const Mask& foreground) {
  if (foreground.width() > kMaxWidth) {
    throw InputError(
        "mask", "",
        "width " + std::to_string(foreground.width()) + " exceeds " + std::to_string(kMaxWidth));
  }
}

void CheckSizes(const RowSpans& p, const ForegroundIndex& f) {
  if (p.width() != f.width() || p.height() != f.height()) {
    throw InputError("spans", "",
                     "sizes " + std::to_string(p.width()) + "x" + std::to_string(p.height()) +
                         " and " + std::to_string(f.width()) + "x" + std::to_string(f.height()) +
                         " differ");
  }
}

void CheckSpans(const RowSpans& p, const ForegroundIndex& f) {
  UMBRA_CHECK(p.normalized(), "CountShape needs normalized spans (RowSpans::Normalize)");
  CheckSizes(p, f);
}

}  // namespace

void ForegroundIndex::Build(const Mask& foreground) {
  CheckWidth(foreground);
  width_ = foreground.width();
  height_ = foreground.height();
  stride_ = static_cast<size_t>(width_) + 1;
  has_blocked_ = false;
  f_.resize(stride_ * static_cast<size_t>(height_));
  u_.clear();
  count_ = 0;
  for (int y = 0; y < height_; ++y) {
    uint16_t* row = f_.data() + y * stride_;
    count_ += PrefixRow(foreground.Row(y), width_,
                        [row](int x, int c) { row[x] = static_cast<uint16_t>(c); });
  }
  count_unblocked_ = count_;
  BuildBitPlanes(foreground, nullptr);
}

void ForegroundIndex::BuildBitPlanes(const Mask& f_not_b, const Mask* not_b) {
  words_ = (width_ + 63) / 64;
  const size_t size = static_cast<size_t>(words_) * static_cast<size_t>(height_);
  f_bits_.assign(size, 0);
  not_b_bits_.clear();
  if (not_b) not_b_bits_.assign(size, 0);
  auto paint = [this](const Mask& m, std::vector<uint64_t>& bits) {
    for (int y = 0; y < height_; ++y)
      for (const Span& s : m.Row(y))
        for (int x = s.x0; x < s.x1; ++x)
          bits[static_cast<size_t>(y) * words_ + x / 64] |= uint64_t{1} << (x % 64);
  };
  paint(f_not_b, f_bits_);
  if (not_b) paint(*not_b, not_b_bits_);
}

void ForegroundIndex::Build(const Mask& foreground, const Mask& blocked) {
  CheckSameSize(foreground, blocked);
  Build(foreground);
  has_blocked_ = true;
  const Mask f_not_b = Diff(foreground, blocked);
  const Mask not_b = Not(blocked);
  u_.resize(stride_ * static_cast<size_t>(height_));
  count_unblocked_ = 0;
  for (int y = 0; y < height_; ++y) {
    Prefix2* row = u_.data() + y * stride_;
    count_unblocked_ += PrefixRow(
        f_not_b.Row(y), width_, [row](int x, int c) { row[x].f_not_b = static_cast<uint16_t>(c); });
    PrefixRow(not_b.Row(y), width_,
              [row](int x, int c) { row[x].not_b = static_cast<uint16_t>(c); });
  }
  BuildBitPlanes(f_not_b, &not_b);
}

ShapeCounts CountShape(const RowSpans& p, const ForegroundIndex& f) {
  CheckSpans(p, f);
  ShapeCounts c;
  c.f = f.count_;
  const Span* spans = p.spans_.data();
  const int32_t* start = p.row_start_.data();
  for (int y = p.ymin_; y <= p.ymax_; ++y) {
    const uint16_t* row = f.f_.data() + y * f.stride_;
    for (int32_t i = start[y]; i < start[y + 1]; ++i) {
      const Span s = spans[i];
      c.p += s.x1 - s.x0;
      c.pf += row[s.x1] - row[s.x0];
    }
  }
  return c;
}

ShapeCounts CountShapeUnblocked(const RowSpans& p, const ForegroundIndex& f) {
  if (!f.has_blocked_) return CountShape(p, f);
  CheckSpans(p, f);
  ShapeCounts c;
  c.f = f.count_unblocked_;
  const Span* spans = p.spans_.data();
  const int32_t* start = p.row_start_.data();
  for (int y = p.ymin_; y <= p.ymax_; ++y) {
    const ForegroundIndex::Prefix2* row = f.u_.data() + y * f.stride_;
    for (int32_t i = start[y]; i < start[y + 1]; ++i) {
      const Span s = spans[i];
      c.p += row[s.x1].not_b - row[s.x0].not_b;
      c.pf += row[s.x1].f_not_b - row[s.x0].f_not_b;
    }
  }
  return c;
}

ShapeCounts CountShapeOfUnion(const RowSpans& p, const ForegroundIndex& f, UnionScratch& scratch) {
  CheckSizes(p, f);
  ShapeCounts c;
  c.f = f.count_unblocked_;
  if (p.raw_.empty()) return c;
  const int words = f.words_;
  if (scratch.words_ != words || scratch.bits_.size() < f.f_bits_.size()) {
    scratch.words_ = words;
    scratch.bits_.assign(f.f_bits_.size(), 0);
  }
  uint64_t* bits = scratch.bits_.data();
  // Paint: OR each span's bits into its row; spans are clipped and non-empty (RowSpans::Add).
  int w_min = words, w_max = -1;
  for (const auto& e : p.raw_) {
    uint64_t* row = bits + static_cast<size_t>(e.y) * words;
    const int x0 = e.span.x0, x1 = e.span.x1 - 1;  // inclusive
    const int w0 = x0 >> 6, w1 = x1 >> 6;
    const uint64_t first = ~uint64_t{0} << (x0 & 63), last = ~uint64_t{0} >> (63 - (x1 & 63));
    w_min = std::min(w_min, w0);
    w_max = std::max(w_max, w1);
    if (w0 == w1) {
      row[w0] |= first & last;
      continue;
    }
    row[w0] |= first;
    for (int w = w0 + 1; w < w1; ++w) row[w] = ~uint64_t{0};
    row[w1] |= last;
  }
  // Count and clear the rectangle painted.
  const bool blocked = !f.not_b_bits_.empty();
  for (int y = p.ymin_; y <= p.ymax_; ++y) {
    const size_t at = static_cast<size_t>(y) * words;
    uint64_t* row = bits + at;
    const uint64_t* fb = f.f_bits_.data() + at;
    if (blocked) {
      const uint64_t* nb = f.not_b_bits_.data() + at;
      for (int w = w_min; w <= w_max; ++w) {
        c.p += std::popcount(row[w] & nb[w]);
        c.pf += std::popcount(row[w] & fb[w]);
        row[w] = 0;
      }
    } else {
      for (int w = w_min; w <= w_max; ++w) {
        c.p += std::popcount(row[w]);
        c.pf += std::popcount(row[w] & fb[w]);
        row[w] = 0;
      }
    }
  }
  return c;
}

}  // namespace umbra::image
